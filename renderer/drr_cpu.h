// CPU reference DRR: the reference every other projector is tested against.
//
// Conventions (the GL passes must match them):
// - A ray is the segment from the source to the centre of a detector pixel; the DRR value
//   is ∫ mu dl along it (mu in 1/mm, l in mm): a line integral, −ln(I/I0).
// - Voxel (i, j, k) is the box centred on grid.index_to_world(i, j, k) reaching half a
//   spacing each way along the grid's axes; the volume box is [-0.5, n-0.5] in index space.
//   Rays are transformed into index space (world_to_index is affine, so the ray parameter
//   and hence lengths carry over), which supports any direction matrix.
// - Exact: Siddon/Jacobs radiological path, mu constant per voxel, every voxel crossing
//   found by an incremental DDA. Rays are clipped exactly to the box of non-zero voxels
//   (the integral elsewhere is 0). Boundaries are half-open: a point exactly on the plane
//   between voxels i and i+1 belongs to i+1, so a ray running along that plane takes voxel
//   i+1's values, one running along a box's lower face counts, one along its upper face
//   (or touching the box only in an edge or corner) gives 0.
// - Trilinear: mu is interpolated between voxel centres. In the outer half voxel (between
//   the last centre and the box face) the edge value is held (clamp to edge, like a GL
//   texture with CLAMP_TO_EDGE), and outside the box mu is 0: a uniform volume integrates
//   to exactly mu × chord, as with the exact method. The ray is clipped exactly to the box
//   (narrowed to one voxel beyond the non-zero box, where the interpolant is provably 0),
//   then split into steps of step_vox × (smallest spacing) mm from the entry point; each
//   step is sampled at its midpoint, and the partial last step is sampled at its own
//   midpoint and weighted by its true length (midpoint rule: exact for mu linear along it).
// - Multithreaded over tiles of pixels (core/parallel.h); the result does not depend on
//   the thread count or on the ROI (each pixel is computed the same way).
#pragma once
#include <array>

#include "core/geometry.h"
#include "core/image.h"
#include "core/volume.h"

namespace lt {

enum class DrrMethod { Exact, Trilinear };

// An attenuation volume ready to project: mu in 1/mm plus the tight box of its non-zero
// voxels, so rays are clipped to what contributes (the integral elsewhere is exactly 0).
struct MuVolume {
    VolumeF mu;
    std::array<int, 3> nz_min{0, 0, 0};  // inclusive voxel bounds of mu > 0
    std::array<int, 3> nz_max{-1, -1, -1};
    bool empty() const { return nz_max[0] < nz_min[0]; }
};
// Takes mu (1/mm, finite, >= 0: negative or non-finite voxels are a UsageError since they
// can only come from a bug upstream) and computes the non-zero box.
MuVolume make_mu_volume(VolumeF mu);

struct DrrOptions {
    DrrMethod method = DrrMethod::Exact;
    double step_vox = 1.0;  // trilinear: step as a fraction of the smallest voxel spacing, [0.001, 8]
    RectI roi;              // empty: the whole detector; else only these pixels are rendered
    int threads = 0;        // 0: all cores
};

// Line integrals (mu·mm) for every detector pixel of `view` (or of opts.roi: the result
// then has the ROI's size, pixel (0,0) being detector pixel (roi.x, roi.y)).
// UsageError when the ROI is not inside the detector or step_vox is out of range.
ImageF render_drr_cpu(const MuVolume& vol, const ViewGeometry& view, const DrrOptions& opts = {});

// A DRR projects the patient from outside: throws UsageError when the source of `view` lies
// inside the voxel grid's box (every projector, CPU and GL, calls this first).
void check_source_outside(const GridGeometry& grid, const ViewGeometry& view);

// One ray's integral, for tests and tools: the segment from_mm -> to_mm.
double integrate_ray_exact(const MuVolume& vol, const glm::dvec3& from_mm, const glm::dvec3& to_mm);
double integrate_ray_trilinear(const MuVolume& vol, const glm::dvec3& from_mm, const glm::dvec3& to_mm, double step_vox);

}  // namespace lt
