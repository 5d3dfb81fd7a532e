#include "core/errors.h"

#include "core/printable.h"

namespace lt {

// Escaped here, once for every reader: a problem that quotes bytes of the file can never
// send a control sequence to the terminal (a reader still cuts long excerpts itself).
InputError::InputError(const std::string& file, const std::string& problem)
    : std::runtime_error(printable(file) + ": " + printable(problem)), file_(file), problem_(printable(problem)) {}

}  // namespace lt
