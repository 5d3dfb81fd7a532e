// One number through a printf format ("%.2f", "%g"...), as text of any length.
#pragma once
#include <cstdio>
#include <string>

namespace lt {

inline std::string format_double(const char* printf_format, double v) {
    const int n = std::snprintf(nullptr, 0, printf_format, v);
    if (n <= 0) return {};
    std::string s(std::size_t(n) + 1, '\0');
    std::snprintf(s.data(), s.size(), printf_format, v);
    s.resize(std::size_t(n));
    return s;
}

}  // namespace lt
