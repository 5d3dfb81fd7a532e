// PLACEHOLDER until its issue lands: replaced by the real command.
#include "app/commands.h"
#include "core/errors.h"

namespace lt {
int cmd_track(const CommandArgs&) { throw UsageError("'track' is not implemented yet"); }
}  // namespace lt
