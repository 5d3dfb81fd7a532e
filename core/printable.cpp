#include "core/printable.h"

#include <cstdint>

namespace lt {
namespace {

// Length of the valid UTF-8 sequence starting at s[i] that encodes a printable character
// (not a C1 control, not a surrogate, not overlong), or 0.
std::size_t utf8_printable_length(std::string_view s, std::size_t i) {
    const auto b = [&](std::size_t k) { return std::uint8_t(s[i + k]); };
    const std::uint8_t c = b(0);
    std::size_t n = 0;
    std::uint32_t cp = 0;
    if (c >= 0xC2 && c <= 0xDF) {
        n = 2;
        cp = c & 0x1Fu;
    } else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        cp = c & 0x0Fu;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        cp = c & 0x07u;
    } else {
        return 0;
    }
    if (i + n > s.size()) return 0;
    for (std::size_t k = 1; k < n; ++k) {
        if ((b(k) & 0xC0u) != 0x80u) return 0;
        cp = (cp << 6) | (b(k) & 0x3Fu);
    }
    const bool overlong = (n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000);
    const bool bad = overlong || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF) || (cp >= 0x80 && cp <= 0x9F) ||
                     (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069);  // bidi overrides
    return bad ? 0 : n;
}

}  // namespace

std::string printable(std::string_view s, std::size_t max_bytes) {
    static const char* hex = "0123456789abcdef";
    std::string out;
    out.reserve(s.size() + 8);
    std::size_t i = 0;
    while (i < s.size()) {
        if (max_bytes > 0 && i >= max_bytes) {
            out += "...";
            break;
        }
        const std::uint8_t c = std::uint8_t(s[i]);
        if (c >= 0x20 && c < 0x7F) {
            out += char(c);
            ++i;
            continue;
        }
        const std::size_t n = c >= 0x80 ? utf8_printable_length(s, i) : 0;
        if (n > 0 && (max_bytes == 0 || i + n <= max_bytes)) {
            out.append(s.substr(i, n));
            i += n;
            continue;
        }
        if (n > 0) {  // a character that would cross the cut
            out += "...";
            break;
        }
        out += "\\x";
        out += hex[c >> 4];
        out += hex[c & 0xF];
        ++i;
    }
    return out;
}

std::string quoted_list(const std::vector<std::string>& names, std::size_t max_items) {
    std::string s;
    for (std::size_t i = 0; i < names.size() && i < max_items; ++i) s += (i ? ", '" : "'") + excerpt(names[i]) + "'";
    if (names.size() > max_items) s += " and " + std::to_string(names.size() - max_items) + " more";
    return s;
}

}  // namespace lt
