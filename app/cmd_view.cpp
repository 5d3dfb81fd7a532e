// PLACEHOLDER until its issue lands: replaced by the real command.
#include "app/commands.h"
#include "core/errors.h"

namespace lt {
int cmd_view(const CommandArgs&) { throw UsageError("'view' is not implemented yet"); }
}  // namespace lt
