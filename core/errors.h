// Typed errors of library code. Only main() turns them into exit codes:
// InputError and UsageError exit with status 2, anything else is a bug.
#pragma once
#include <stdexcept>
#include <string>

namespace lt {

// A file we were given is wrong (truncated, mismatched, absurd, NaN...).
// what() is the one-line message: "<file>: <problem>".
class InputError : public std::runtime_error {
public:
    InputError(const std::string& file, const std::string& problem);
    const std::string& file() const { return file_; }
    const std::string& problem() const { return problem_; }

private:
    std::string file_;
    std::string problem_;
};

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
