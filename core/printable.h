// Bytes from a file (or from anywhere else) made safe to print on a terminal: control bytes,
// DEL, C1 controls and bytes that are not valid UTF-8 become \xNN, so an error message can
// never carry an escape sequence to the user's terminal. Valid UTF-8 text (°, ×, names) stays.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace lt {

// `s` escaped as above. When `max_bytes` > 0, at most that many input bytes are shown and
// "..." marks the cut (at a character boundary). Idempotent on its own output.
std::string printable(std::string_view s, std::size_t max_bytes = 0);

// An excerpt of file content for a message: escaped and cut to 60 bytes.
inline std::string excerpt(std::string_view s) { return printable(s, 60); }

// Names read from a file, as a message lists them: 'a', 'b', each an excerpt; at most
// `max_items`, then "and N more".
std::string quoted_list(const std::vector<std::string>& names, std::size_t max_items = 20);

}  // namespace lt
