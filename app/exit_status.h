// lungtrack's exit statuses: what main() turns each typed error (core/errors.h) into, with its
// one-line message. The table is printed by `lungtrack --help` and the man page and stands in
// README.md ("Exit statuses"; tests/app/exit_status_test.cpp keeps them the same).
#pragma once
#include <cstdio>
#include <string>
#include <vector>

namespace lt {

enum class ExitStatus : int {
    Ok = 0,
    Bug = 1,          // anything untyped: an internal error
    BadInput = 2,     // InputError, UsageError: a file we read or an option is wrong
    CannotWrite = 3,  // OutputError: a full disk, a read-only or vanished folder, a folder in the way
    NoGl = 4,         // GlError: no OpenGL 4.5 context (no driver, LT_GL_DISABLE), or the driver refused a shader or call
    OutOfMemory = 5,  // std::bad_alloc: the machine ran out (inputs over the memory budget are BadInput)
};

struct ExitStatusRow {
    ExitStatus status;
    const char* meaning;
};
const std::vector<ExitStatusRow>& exit_status_rows();
// "  0  done\n  1  a bug ...\n": one line per status, for --help and the man page.
std::string exit_status_table();

// Inside a catch block: writes the current exception's one-line message for command `cmd` to
// `err` and returns its status (Bug for anything untyped).
ExitStatus report_current_exception(const std::string& cmd, std::FILE* err);

}  // namespace lt
