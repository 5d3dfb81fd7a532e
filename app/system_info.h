// What a report says about the machine: the CPU model (from /proc/cpuinfo).
#pragma once
#include <string>

namespace lt {

std::string cpu_model();  // "unknown CPU" when /proc/cpuinfo has no model name

}  // namespace lt
