// Placeholder until the projection readers (.his/.hnd/.xim, RTK XML) land: the vendor
// formats' convert_projections replaces this file (app/convert.h).
#include "app/convert.h"
#include "core/errors.h"

namespace lt {

int convert_projections(const CommandArgs&) { throw UsageError("--projections: not available"); }

}  // namespace lt
