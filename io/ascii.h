// ASCII case folding for file names, extensions and keys (locale-free).
#pragma once
#include <cctype>
#include <string>

namespace lt {

inline std::string ascii_lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

}  // namespace lt
