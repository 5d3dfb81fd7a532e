// The patient lies off the plan: a rigid setup error (rotation about the isocentre, then a
// shift) that geometry.json does not know about. Projecting the displaced patient through the
// planned geometry equals projecting the planned patient through the inversely moved views.
#pragma once
#include <cstdint>

#include <glm/glm.hpp>

#include "core/geometry.h"

namespace lt::sim {

struct SetupError {
    glm::dvec3 shift_mm{0.0};         // LPS, applied after the rotation
    glm::dvec3 rotation_deg{0.0};     // about x, then y, then z (right-handed), through the isocentre
    glm::dvec3 isocenter_mm{0.0};

    glm::dmat3 rotation() const;
    // Planned (CT) patient coordinates -> where that anatomy really is in the room.
    glm::dvec3 to_room(const glm::dvec3& planned_mm) const;
    glm::dvec3 to_planned(const glm::dvec3& room_mm) const;
    // The view as the planned patient sees it: source and detector moved by the inverse error.
    ViewGeometry view_in_patient(const ViewGeometry& room_view) const;
};

// A random error: shift of uniform direction and length in [0.4, 1]·max_shift_mm, each
// rotation uniform in ±max_rotation_deg. Deterministic from the seed.
SetupError random_setup_error(std::uint64_t seed, double max_shift_mm, double max_rotation_deg,
                              const glm::dvec3& isocenter_mm);

}  // namespace lt::sim
