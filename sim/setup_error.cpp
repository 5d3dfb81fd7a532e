#include "sim/setup_error.h"

#include <cmath>

#include "core/rigid_pose.h"
#include "sim/rng.h"

namespace lt::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

glm::dmat3 SetupError::rotation() const { return rotation_xyz_deg(rotation_deg); }

glm::dvec3 SetupError::to_room(const glm::dvec3& p) const {
    return isocenter_mm + rotation() * (p - isocenter_mm) + shift_mm;
}

glm::dvec3 SetupError::to_planned(const glm::dvec3& q) const {
    return isocenter_mm + glm::transpose(rotation()) * (q - shift_mm - isocenter_mm);
}

ViewGeometry SetupError::view_in_patient(const ViewGeometry& v) const {
    const glm::dmat3 rt = glm::transpose(rotation());
    ViewGeometry out = v;
    out.source_mm = to_planned(v.source_mm);
    out.detector_centre_mm = to_planned(v.detector_centre_mm);
    out.u_axis = rt * v.u_axis;
    out.v_axis = rt * v.v_axis;
    return out;
}

SetupError random_setup_error(std::uint64_t seed, double max_shift_mm, double max_rotation_deg,
                              const glm::dvec3& iso) {
    Rng rng(hash_combine(seed, 0x5E7u));
    SetupError e;
    e.isocenter_mm = iso;
    const double zc = rng.uniform(-1.0, 1.0), ph = rng.uniform(0.0, 2.0 * kPi);
    const glm::dvec3 dir(std::sqrt(1 - zc * zc) * std::cos(ph), std::sqrt(1 - zc * zc) * std::sin(ph), zc);
    e.shift_mm = dir * (max_shift_mm * rng.uniform(0.4, 1.0));
    for (int a = 0; a < 3; ++a) e.rotation_deg[a] = rng.uniform(-max_rotation_deg, max_rotation_deg);
    return e;
}

}  // namespace lt::sim
