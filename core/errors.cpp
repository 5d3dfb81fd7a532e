#include "core/errors.h"

#include <cerrno>
#include <cstring>

#include "core/printable.h"

namespace lt {

// Escaped here, once for every reader and writer: a problem that quotes bytes of the file can
// never send a control sequence to the terminal (a reader still cuts long excerpts itself),
// and a message is always one line.
FileError::FileError(const std::string& file, const std::string& problem)
    : std::runtime_error(printable(file) + ": " + printable(problem)), file_(file), problem_(printable(problem)) {}

std::string last_system_error() { return errno ? std::strerror(errno) : "unknown reason"; }

}  // namespace lt
