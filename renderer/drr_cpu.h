// CPU reference DRR: the reference every other projector is tested against.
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
MuVolume make_mu_volume(VolumeF mu);

struct DrrOptions {
    DrrMethod method = DrrMethod::Exact;
    double step_vox = 1.0;  // trilinear: step as a fraction of the smallest voxel spacing
    RectI roi;              // empty: the whole detector; else only these pixels are rendered
    int threads = 0;        // 0: all cores
};

// Line integrals (mu·mm) for every detector pixel of `view` (or of opts.roi: the result
// then has the ROI's size, pixel (0,0) being detector pixel (roi.x, roi.y)).
ImageF render_drr_cpu(const MuVolume& vol, const ViewGeometry& view, const DrrOptions& opts = {});

// One ray's integral, for tests and tools: the segment source -> end_mm.
double integrate_ray_exact(const MuVolume& vol, const glm::dvec3& from_mm, const glm::dvec3& to_mm);
double integrate_ray_trilinear(const MuVolume& vol, const glm::dvec3& from_mm, const glm::dvec3& to_mm, double step_vox);

}  // namespace lt
