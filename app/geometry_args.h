// --geometry and --isocenter-mm, read the same way by track, view, drr and convert. A vendor scan
// folder or an RTK XML does not say where the isocentre lies in the planning CT (the plan does):
// without --isocenter-mm such a geometry keeps (0, 0, 0), RTK's convention.
#pragma once
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "app/args.h"
#include "core/geometry.h"

namespace lt {

// --isocenter-mm X,Y,Z (CT patient coordinates, mm) when given; UsageError for non-finite or
// absurd values (beyond 100 m).
std::optional<glm::dvec3> parse_isocenter(const Args& a);

// The acquisition at `path` (io/case_inputs.h read_geometry_input), its isocentre replaced by
// --isocenter-mm when that is given.
CbctGeometry read_geometry_arg(const Args& a, const std::string& path);

}  // namespace lt
