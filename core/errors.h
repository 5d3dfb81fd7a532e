// Typed errors of library code. Only main() turns them into exit codes:
// InputError and UsageError exit with status 2; OutputError (and GlError, out of memory) with 3:
// the machine failed us, not the input; anything else is a bug (1).
#pragma once
#include <stdexcept>
#include <string>

namespace lt {

// A problem with one file: what() is the one-line message "<file>: <problem>".
class FileError : public std::runtime_error {
public:
    FileError(const std::string& file, const std::string& problem);
    const std::string& file() const { return file_; }
    const std::string& problem() const { return problem_; }

private:
    std::string file_;
    std::string problem_;
};

// A file we were given is wrong (truncated, mismatched, absurd, NaN...).
class InputError : public FileError {
public:
    using FileError::FileError;
};

// A file we were asked to write could not be written (a full disk, a read-only or vanished
// folder, a folder in the way).
class OutputError : public FileError {
public:
    using FileError::FileError;
};

// The system's reason for the last failed call (errno), for OutputError's problem.
std::string last_system_error();

// A command-line option or parameter is wrong.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The GL context, a shader or a GL call failed.
class GlError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// What one input may make us allocate: core/memory_budget.h (memory_budget_bytes()).

}  // namespace lt
