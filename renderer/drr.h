// The DRR contract every projector (the CPU reference in drr_cpu.h, the GL passes in gl_drr.h)
// implements: the methods, the options, the attenuation volume they read, the checks they all
// make before rendering, and the detector-to-index-space set-up of the rays.
//
// Conventions (each projector must match them):
// - A ray is the segment from the source to the centre of a detector pixel; the DRR value
//   is ∫ mu dl along it (mu in 1/mm, l in mm): a line integral, −ln(I/I0).
// - Voxel (i, j, k) is the box centred on grid.index_to_world(i, j, k) reaching half a
//   spacing each way along the grid's axes; the volume box is [-0.5, n-0.5] in index space.
//   Rays are transformed into index space (world_to_index is affine, so the ray parameter
//   and hence lengths carry over), which supports any direction matrix.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"
#include "core/volume.h"

namespace lt {

enum class DrrMethod {
    Exact,      // Siddon/Jacobs radiological path, mu constant per voxel (CPU and GL)
    Trilinear,  // trilinear ray march at DrrOptions::step_vox (CPU, and GL's ray-march pass)
    Slices,     // the paper's two-directional slice rendering (a GL pass only)
};
// "exact", "trilinear", "slices".
std::string to_string(DrrMethod m);

// An attenuation volume ready to project: mu in 1/mm plus the tight box of its non-zero
// voxels, so rays are clipped to what contributes (the integral elsewhere is exactly 0).
// mu.grid is the CT's grid: the index space of the boxes and of the rays. mu.voxels holds the
// voxels of the kept box only (x fastest): the whole grid, or for a volume that is zero outside
// a small box (the tumour-only one) that box grown by what the renderers read past it, so three
// whole float copies of a 512x512x200 CT are not needed; the voxels outside it are 0.
struct MuVolume {
    VolumeF mu;
    std::array<int, 3> nz_min{0, 0, 0};  // inclusive voxel bounds of mu > 0
    std::array<int, 3> nz_max{-1, -1, -1};
    std::array<int, 3> kept_min{0, 0, 0};   // first voxel of mu.voxels
    std::array<int, 3> kept_size{0, 0, 0};  // its size; all 0: the whole grid
    // Which kBlockVox^3 blocks of the grid hold a voxel > 0 (x fastest; block b covers voxels
    // b*kBlockVox .. b*kBlockVox + kBlockVox - 1): the CPU exact walk skips the others, whose
    // integral is exactly 0 (issue #15: bone is a few percent of the body, air a fifth of the box).
    // Empty: not computed (a volume made by hand, or a kept box), every voxel is walked.
    static constexpr int kBlockVox = 16;
    std::vector<std::uint8_t> block_occupied;
    std::array<int, 3> blocks{0, 0, 0};
    bool empty() const { return nz_max[0] < nz_min[0]; }
    std::array<int, 3> kept() const { return kept_size[0] == 0 ? mu.grid.size : kept_size; }
    // mu.voxels holds the kept box (a volume that was never built does not).
    bool built() const {
        const std::array<int, 3> k = kept();
        return mu.voxels.size() == std::size_t(k[0]) * std::size_t(k[1]) * std::size_t(k[2]);
    }
    // Voxel (i, j, k) of the grid, which must lie in the kept box.
    const float* voxel(int i, int j, int k) const {
        const std::array<int, 3> n = kept();
        return mu.voxels.data() + (std::size_t(k - kept_min[2]) * std::size_t(n[1]) + std::size_t(j - kept_min[1])) * std::size_t(n[0]) +
               std::size_t(i - kept_min[0]);
    }
};
// Takes mu (1/mm, finite, >= 0: negative or non-finite voxels are a UsageError since they
// can only come from a bug upstream) and computes the non-zero box.
MuVolume make_mu_volume(VolumeF mu);
// Fills block_occupied from mu.voxels for a whole-grid volume whose blocks are at most
// kMaxOccupiedBlockShare occupied (a kept box, or a denser volume, is left without one).
constexpr double kMaxOccupiedBlockShare = 0.25;
void compute_block_occupancy(MuVolume& v);
// The box of voxels a renderer reads for a volume with non-zero box [nz_min, nz_max]: one voxel
// before it and two after (the trilinear sampler reads the voxel past its clamp), within the grid.
void renderer_read_box(const std::array<int, 3>& grid_size, const std::array<int, 3>& nz_min,
                       const std::array<int, 3>& nz_max, std::array<int, 3>& lo, std::array<int, 3>& size);

struct DrrOptions {
    DrrMethod method = DrrMethod::Exact;
    double step_vox = 1.0;  // trilinear: step as a fraction of the smallest voxel spacing, [0.001, 8]
    RectI roi;              // empty: the whole detector; else only these pixels are rendered
    int threads = 0;        // 0: all cores (CPU only)
};

// The checks every projector makes first (UsageError each):
// A DRR projects the patient from outside: the source of `view` must lie outside the voxel grid's box.
void check_source_outside(const GridGeometry& grid, const ViewGeometry& view);
// The ROI to render: the whole detector when `roi` is empty; it must lie inside the detector.
// `who` starts the message ("DRR", "GL DRR").
RectI checked_drr_roi(const ViewGeometry& view, const RectI& roi, const char* who = "DRR");
// The trilinear step must be in [0.001, 8] voxels.
void check_drr_step(double step_vox);

// The index-space box outside which the trilinear interpolant of a volume with non-zero box
// [nz_min, nz_max] is exactly 0 (one voxel beyond it, within the grid's box [-0.5, n-0.5]).
struct IndexBox {
    glm::dvec3 lo{0.0}, hi{0.0};
};
IndexBox trilinear_clip_box(const std::array<int, 3>& grid_size, const std::array<int, 3>& nz_min,
                            const std::array<int, 3>& nz_max);

// Pixel centres are affine in (c, r), in world and in index space alike: the source and the
// centre of pixel (c0, r0) in index space and one pixel step along u and v, with the same in
// world mm relative to the source. Every projector walks its rays from this.
struct ViewInIndex {
    glm::dvec3 src_i, p00_i, du_i, dv_i;  // p00: pixel (c0, r0)
    glm::dvec3 p00_w, du_w, dv_w;         // the same in world mm
    glm::dvec3 rel00_w;                   // p00_w minus the source
};
ViewInIndex view_in_index(const GridGeometry& grid, const ViewGeometry& view, int c0 = 0, int r0 = 0);

double min_spacing_mm(const GridGeometry& grid);

}  // namespace lt
