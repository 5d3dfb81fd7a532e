#include "core/errors.h"

#include <cerrno>
#include <cstring>

namespace lt {

FileError::FileError(const std::string& file, const std::string& problem)
    : std::runtime_error(file + ": " + problem), file_(file), problem_(problem) {}

std::string last_system_error() { return errno ? std::strerror(errno) : "unknown reason"; }

}  // namespace lt
