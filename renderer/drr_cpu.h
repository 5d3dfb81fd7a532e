// CPU reference DRR: the reference every other projector is tested against.
//
// Conventions: those of renderer/drr.h (the contract the GL passes share), and:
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
#include "renderer/drr.h"

namespace lt {

// Line integrals (mu·mm) for every detector pixel of `view` (or of opts.roi: the result
// then has the ROI's size, pixel (0,0) being detector pixel (roi.x, roi.y)).
// UsageError when a check of renderer/drr.h fails or the method is Slices (a GL pass only);
// std::logic_error for a volume that was never built (a tracking scene's full CT).
ImageF render_drr_cpu(const MuVolume& vol, const ViewGeometry& view, const DrrOptions& opts = {});

// One ray's integral, for tests and tools: the segment from_mm -> to_mm.
double integrate_ray_exact(const MuVolume& vol, const glm::dvec3& from_mm, const glm::dvec3& to_mm);
double integrate_ray_trilinear(const MuVolume& vol, const glm::dvec3& from_mm, const glm::dvec3& to_mm, double step_vox);

}  // namespace lt
