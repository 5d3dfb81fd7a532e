// Nothing half-written: write to a temporary name beside the target, then rename.
#pragma once
#include <functional>
#include <string>

namespace lt {

// Temporary path beside `path` that keeps its extension (so writers that pick the
// format by extension still work): "dir/name.tmp-<pid>-<n>.ext".
std::string temporary_path_for(const std::string& path);

// Calls write(tmp_path), then renames tmp_path to path. On any exception the
// temporary file is removed and the exception propagates; `path` is untouched. A failed rename
// is an OutputError naming `path`; `write` throws OutputError(path, ...) for its own failures.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

// Convenience: whole file from a string (OutputError naming `path` when it cannot be written).
void write_text_atomically(const std::string& path, const std::string& contents);

}  // namespace lt
