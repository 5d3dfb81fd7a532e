// Analytic solids for the phantom and their anti-aliased voxelisation ("painting").
// Each solid gives a signed distance bound f(p) (mm, negative inside) that is 1-Lipschitz,
// so |f| > half a voxel diagonal proves a voxel is wholly inside or outside; only edge
// voxels are super-sampled.
#pragma once
#include <functional>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "core/volume.h"

namespace lt::sim {

struct Box3 {
    glm::dvec3 lo{0.0}, hi{0.0};
    bool empty() const { return hi.x < lo.x || hi.y < lo.y || hi.z < lo.z; }
};

class Solid {
public:
    virtual ~Solid() = default;
    virtual double field(const glm::dvec3& p_mm) const = 0;  // 1-Lipschitz, < 0 inside
    virtual Box3 bounds() const = 0;                          // contains the whole solid
    bool inside(const glm::dvec3& p_mm) const { return field(p_mm) < 0.0; }
};
using SolidPtr = std::shared_ptr<const Solid>;

// Ellipsoid with semi-axes r along the columns of `axes` (a rotation; identity by default).
SolidPtr ellipsoid(glm::dvec3 centre_mm, glm::dvec3 radii_mm, glm::dmat3 axes = glm::dmat3(1.0));
inline SolidPtr sphere(glm::dvec3 centre_mm, double radius_mm) { return ellipsoid(centre_mm, glm::dvec3(radius_mm)); }
// Elliptic cylinder along z: (x-cx)²/a² + (y-cy)²/b² < 1, z0 < z < z1.
SolidPtr elliptic_cylinder_z(double cx, double cy, double a, double b, double z0, double z1);
// Segment a-b swept by a sphere of radius r.
SolidPtr capsule(glm::dvec3 a_mm, glm::dvec3 b_mm, double radius_mm);
SolidPtr box(glm::dvec3 lo_mm, glm::dvec3 hi_mm);
SolidPtr intersect(SolidPtr a, SolidPtr b);
SolidPtr subtract(SolidPtr a, SolidPtr b);
SolidPtr unite(std::vector<SolidPtr> parts);

// HU of the material at a point (texture); evaluated at voxel centres.
using Material = std::function<double(const glm::dvec3& p_mm)>;
inline Material constant_hu(double hu) {
    return [hu](const glm::dvec3&) { return hu; };
}

// Fraction of voxel (i, j, k) inside `s` (grid axes must be the identity direction).
double voxel_coverage(const Solid& s, const GridGeometry& g, int i, int j, int k, int samples_per_axis = 3);

// Painter's algorithm with partial-volume blending: hu += coverage · (material − hu).
void paint(VolumeF& hu, const Solid& s, const Material& m);

}  // namespace lt::sim
