// PLACEHOLDER until its issue lands: replaced by the real command.
#include "app/commands.h"
#include "core/errors.h"

namespace lt {
int cmd_drr(const CommandArgs&) { throw UsageError("'drr' is not implemented yet"); }
}  // namespace lt
