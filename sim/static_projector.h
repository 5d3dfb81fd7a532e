// A fast CPU projector for the static anatomy. project(): Joseph's method — each ray is
// sampled once per voxel slice across its major axis (bilinear within the slice, weight =
// slice spacing / cos), slices outer and rays inner over slice-major copies of the volume,
// so each slice stays in cache while all rays cross it. integrate(): a trilinear ray march
// (midpoint rule) for single rays. Both clip to the box of non-zero voxels. The simulator
// projects a downsampled copy of the anatomy on a binned detector with it;
// renderer/drr_cpu stays the reference.
#pragma once
#include <array>

#include "core/geometry.h"
#include "core/image.h"
#include "core/volume.h"
#include "renderer/volume_downsample.h"  // downsample_mean, used with the projector

namespace lt::sim {

class StaticProjector {
public:
    // mu in 1/mm on any axis-aligned grid (identity direction).
    explicit StaticProjector(const VolumeF& mu, double step_vox = 1.0);
    // Line integrals for every pixel of `view`.
    ImageF project(const ViewGeometry& view) const;
    // One ray from a to b (mm).
    double integrate(const glm::dvec3& a_mm, const glm::dvec3& b_mm) const;

private:
    struct SliceStack {            // the volume with slices across one axis, padded in-slice
        int np = 0, nq = 0;        // padded in-slice sizes (p fastest)
        std::vector<float> data;   // slice s at data[s · np · nq]
    };
    GridGeometry grid_;
    std::array<SliceStack, 3> stacks_;
    std::array<int, 3> nz_lo_{0, 0, 0}, nz_hi_{-1, -1, -1};
    int nx_ = 0, ny_ = 0, nz_ = 0;                   // padded sizes
    std::vector<float> data_;
    glm::dvec3 box_lo_{0.0}, box_hi_{-1.0};          // clip box, unpadded index coords
    double step_mm_ = 1.0;
};

// Bilinear upsampling of a binned detector image back to full resolution: binned pixel
// b covers full pixels [b·f, b·f + f), so its centre sits at full coordinate b·f + (f−1)/2.
ImageF upsample_binned(const ImageF& binned, int factor, int cols, int rows);

}  // namespace lt::sim
