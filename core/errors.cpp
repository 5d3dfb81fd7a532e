#include "core/errors.h"

namespace lt {

InputError::InputError(const std::string& file, const std::string& problem)
    : std::runtime_error(file + ": " + problem), file_(file), problem_(problem) {}

}  // namespace lt
