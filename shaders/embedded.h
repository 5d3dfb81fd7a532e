// GLSL sources compiled into the binary (generated from shaders/*.glsl at build time).
#pragma once
#include <string_view>

namespace lt {
// Source text of shaders/<name> (e.g. "drr_raymarch.comp.glsl"); empty when unknown.
std::string_view embedded_shader(std::string_view name);
}  // namespace lt
