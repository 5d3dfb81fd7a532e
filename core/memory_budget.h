// The memory budget: the most one input (a volume, a projection stack, an image) may make us
// allocate. Readers check their sizes against it before allocating, so an absurd header is
// refused with an InputError instead of exhausting the machine.
//
// Default: half of the machine's physical memory (sysconf), so a 128 GiB workstation reads a
// large CT that an 8 GiB laptop refuses. LT_MEMORY_BUDGET_GB (a positive number of GiB, e.g.
// 0.5) overrides it; `lungtrack --memory-budget-gb G <command>` sets that variable for the run.
#pragma once
#include <cstddef>
#include <string>

namespace lt {

inline constexpr const char* kMemoryBudgetEnv = "LT_MEMORY_BUDGET_GB";

// Bytes: LT_MEMORY_BUDGET_GB when set, else half of physical memory (8 GiB if sysconf cannot
// say). A set but malformed variable is a UsageError naming it.
std::size_t memory_budget_bytes();

// Half of physical memory, or 8 GiB when the system does not report it.
std::size_t machine_memory_budget_bytes();

// "0.5" -> 512 MiB. UsageError (naming `what`) unless a finite number > 0 and at most 2^20 GiB.
std::size_t parse_memory_budget_gb(const std::string& text, const std::string& what);

}  // namespace lt
