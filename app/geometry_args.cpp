#include "app/geometry_args.h"

#include <cmath>

#include "core/errors.h"
#include "io/case_inputs.h"

namespace lt {

std::optional<glm::dvec3> parse_isocenter(const Args& a) {
    if (!a.has("isocenter-mm")) return std::nullopt;
    const std::vector<double> v = a.numbers("isocenter-mm", 3);
    for (double x : v)
        if (!(std::fabs(x) <= 1e5)) throw UsageError("option --isocenter-mm: each coordinate must be within 100 m");
    return glm::dvec3(v[0], v[1], v[2]);
}

CbctGeometry read_geometry_arg(const Args& a, const std::string& path) {
    const std::optional<glm::dvec3> iso = parse_isocenter(a);  // checked before reading anything
    CbctGeometry g = read_geometry_input(path);
    if (iso) g.isocenter_mm = *iso;
    return g;
}

}  // namespace lt
