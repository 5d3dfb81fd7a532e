// DRR passes on the GPU (one GL 4.5 context, see gl_context.h):
// The contract (methods, checks, ray set-up) is renderer/drr.h, shared with the CPU reference.
//  - exact: Siddon/Jacobs radiological path as a per-pixel DDA (the CPU Exact rule);
//  - ray march: a compute shader with the CPU trilinear rule of renderer/drr_cpu.h (so the two
//    agree to float rounding at the same step), over any detector ROI;
//  - two-directional slices (paper, section III): the voxel planes i = const and j = const drawn
//    as textured quads in the projective geometry of the view, summed by additive blending,
//    then the integral-length adjustment pass.
#pragma once
#include <array>

#include "core/geometry.h"
#include "core/image.h"
#include "renderer/drr.h"
#include "renderer/gl_program.h"
#include "renderer/gl_resources.h"

namespace lt {

class GlContext;

// A MuVolume on the GPU: the r32f 3D texture of its non-zero box grown by one voxel (the only
// part either pass can read), with the grid it came from.
class GlVolume {
public:
    GlVolume() = default;
    explicit GlVolume(const MuVolume& vol);
    bool empty() const { return empty_; }
    const GridGeometry& grid() const { return grid_; }

    GridGeometry grid_;
    std::array<int, 3> nz_min{0, 0, 0}, nz_max{-1, -1, -1};
    std::array<int, 3> tex_origin{0, 0, 0}, tex_size{0, 0, 0};
    GlTexture texture;
    bool empty_ = true;
};

// How the two-directional rendering splits the cone between the i-plane and j-plane sets.
enum class SliceSplit {
    Balanced,    // plane through the source where rays cross both plane sets equally often
    VolumeEdge,  // the paper's plane through the source and the volume edge between the faces it sees
};

struct GlRaymarchOptions {
    double step_vox = 1.0;  // as DrrOptions::step_vox: fraction of the smallest spacing, [0.001, 8]
    RectI roi;              // empty: whole detector
};

class GlDrr {
public:
    explicit GlDrr(GlContext& ctx);
    ~GlDrr();

    // The pass of `opts.method` (Exact -> exact, Trilinear -> raymarch at opts.step_vox,
    // Slices -> slices, balanced split) over opts.roi: what `lungtrack drr --backend gl` needs.
    // opts.threads is unused.
    ImageF render(const GlVolume& vol, const ViewGeometry& view, const DrrOptions& opts);

    // Trilinear ray march; ROI-sized result (UsageError for a bad ROI or step).
    ImageF raymarch(const GlVolume& vol, const ViewGeometry& view, const GlRaymarchOptions& opts = {});
    // Exact radiological path (the CPU Exact rule, as a DDA per pixel); ROI-sized result.
    ImageF exact(const GlVolume& vol, const ViewGeometry& view, const RectI& roi = {});
    // Two-directional slice rendering; ROI-sized result. The volume's k axis must be along the
    // orbit axis z (i and j perpendicular to it), as for any axial CT; UsageError otherwise.
    ImageF slices(const GlVolume& vol, const ViewGeometry& view, const RectI& roi = {},
                  SliceSplit split = SliceSplit::Balanced);

    // Same passes, result left on the GPU (render_to_gpu: the pass of opts.method, as render): an SSBO of roi.w*roi.h floats (row-major) that
    // the NCC passes can read without a round trip. The buffer belongs to this GlDrr and is
    // overwritten by its next pass.
    const GlBuffer& render_to_gpu(const GlVolume& vol, const ViewGeometry& view, const DrrOptions& opts);
    const GlBuffer& raymarch_to_gpu(const GlVolume& vol, const ViewGeometry& view, const GlRaymarchOptions& opts);
    const GlBuffer& exact_to_gpu(const GlVolume& vol, const ViewGeometry& view, const RectI& roi = {});
    const GlBuffer& slices_to_gpu(const GlVolume& vol, const ViewGeometry& view, const RectI& roi = {},
                                  SliceSplit split = SliceSplit::Balanced);

private:
    void ensure_out(std::size_t floats);
    const GlBuffer& zero_out();  // the output buffer, cleared (an empty volume or ROI)
    GlContext& ctx_;
    GlProgram raymarch_prog_, exact_prog_, slices_prog_, adjust_prog_;
    GlBuffer out_;
    std::size_t out_floats_ = 0;
    GlTexture slice_accum_;
    GlFramebuffer slice_fbo_;
    int accum_w_ = 0, accum_h_ = 0;
    unsigned vao_ = 0;
};

}  // namespace lt
