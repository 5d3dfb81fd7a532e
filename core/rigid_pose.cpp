#include "core/rigid_pose.h"

#include <cmath>

namespace lt {
namespace {

// Right-handed rotation by `rad` about axis 0, 1 or 2 (glm: m[col][row]).
glm::dmat3 axis_rotation(int axis, double rad) {
    const double c = std::cos(rad), s = std::sin(rad);
    glm::dmat3 m(1.0);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    m[a][a] = c;
    m[b][a] = -s;
    m[a][b] = s;
    m[b][b] = c;
    return m;
}

}  // namespace

glm::dmat3 rotation_xyz_deg(const glm::dvec3& angles_deg) {
    const glm::dvec3 r = angles_deg * (M_PI / 180.0);
    return axis_rotation(2, r.z) * axis_rotation(1, r.y) * axis_rotation(0, r.x);
}

GridGeometry posed_grid(const GridGeometry& grid, const RigidPose& pose) {
    GridGeometry g = grid;
    g.origin_mm = pose.to_room(grid.origin_mm);
    g.direction = pose.rotation() * grid.direction;
    return g;
}

}  // namespace lt
