// Nothing half-written: write to a temporary name beside the target, then rename.
#pragma once
#include <functional>
#include <string>

namespace lt {

// Temporary path beside `path` that keeps its extension (so writers that pick the
// format by extension still work): "dir/name.tmp-<pid>-<n>.ext".
std::string temporary_path_for(const std::string& path);

// Calls write(tmp_path), flushes the temporary to disk (fsync), renames it to path, then
// syncs the folder. On any exception the temporary file is removed and the exception
// propagates; `path` is untouched. A failed rename or flush is an OutputError naming `path`;
// `write` throws OutputError(path, ...) for its own failures. A process killed at any point
// leaves `path` as it was before or as written, never partial (tests/app/atomic_kill_test.cpp).
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

// Convenience: whole file from a string (OutputError naming `path` when it cannot be written).
void write_text_atomically(const std::string& path, const std::string& contents);

// Creates the output folder `dir` (and its parents) when missing. OutputError(dir, "cannot
// create the folder: <why>") when that fails or something other than a folder is in the way.
void create_output_folder(const std::string& dir);

}  // namespace lt
