// A rigid pose of the patient about the isocentre: where the planned (CT) anatomy really lies
// in the room. Same convention as the simulator's setup error (sim/setup_error.h): rotate by
// R = Rz·Ry·Rx (right-handed, degrees about the LPS x, y, z axes) about the isocentre, then
// shift. Applied to a voxel grid it moves the grid (origin, direction), never the voxels.
#pragma once
#include <glm/glm.hpp>

#include "core/volume.h"

namespace lt {

// Rz(z)·Ry(y)·Rx(x) for angles in degrees: x first, then y, then z.
glm::dmat3 rotation_xyz_deg(const glm::dvec3& angles_deg);

struct RigidPose {
    glm::dvec3 shift_mm{0.0};      // LPS, applied after the rotation
    glm::dvec3 rotation_deg{0.0};  // about x, then y, then z, through the isocentre
    glm::dvec3 isocenter_mm{0.0};

    glm::dmat3 rotation() const { return rotation_xyz_deg(rotation_deg); }
    // Planned (CT) coordinates -> room coordinates.
    glm::dvec3 to_room(const glm::dvec3& planned_mm) const {
        return isocenter_mm + rotation() * (planned_mm - isocenter_mm) + shift_mm;
    }
    bool is_identity() const { return shift_mm == glm::dvec3(0.0) && rotation_deg == glm::dvec3(0.0); }
};

// The grid whose voxel (i, j, k) sits at pose.to_room(grid.index_to_world(i, j, k)): the
// origin moved, the direction matrix rotated (still orthonormal), size and spacing unchanged.
GridGeometry posed_grid(const GridGeometry& grid, const RigidPose& pose);

}  // namespace lt
