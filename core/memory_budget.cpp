#include "core/memory_budget.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>

#include "core/errors.h"
#include "core/printable.h"

namespace lt {

std::size_t machine_memory_budget_bytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page_bytes = ::sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page_bytes <= 0) return std::size_t(8) << 30;
    return std::size_t(pages) / 2 * std::size_t(page_bytes);
}

std::size_t parse_memory_budget_gb(const std::string& text, const std::string& what) {
    char* end = nullptr;
    const double gb = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(gb) || !(gb > 0.0) || gb > 1048576.0)
        throw UsageError(what + ": '" + printable(text, 40) + "' is not a number of GiB above 0");
    const double bytes = gb * double(std::size_t(1) << 30);
    return bytes < 1.0 ? std::size_t(1) : std::size_t(bytes);
}

std::size_t memory_budget_bytes() {
    const char* env = std::getenv(kMemoryBudgetEnv);
    if (env) return parse_memory_budget_gb(env, kMemoryBudgetEnv);
    return machine_memory_budget_bytes();
}

}  // namespace lt
