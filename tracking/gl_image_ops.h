// The tracker's image operations as GL compute passes over GPU buffers (row-major floats):
// per-pixel ones write a buffer, reductions send back only their sums. Same semantics and
// numbers as the CPU reference, tracking/image_ops.h and intensify.h (tests/gl hold them to it).
#pragma once
#include "core/image.h"
#include "renderer/gl_program.h"
#include "renderer/gl_resources.h"
#include "tracking/image_ops.h"
#include "tracking/intensify.h"

namespace lt {

class GlContext;

class GlImageOps {
public:
    explicit GlImageOps(GlContext& ctx);

    // dst must hold w*h floats (src: sw x sh).
    void crop_bilinear(const GlBuffer& src, int sw, int sh, double x0, double y0, int w, int h, const GlBuffer& dst);
    void downsample2(const GlBuffer& src, int sw, int sh, const GlBuffer& dst);
    void histogram_equalize(const GlBuffer& src, int n, const GlBuffer& dst);
    void subtract_model(const GlBuffer& proj, const GlBuffer& drr, int w, int h, const IntensityModel& m,
                        const GlBuffer& dst);

    CentroidSums centroid_sums(const GlBuffer& img, int w, int h);
    StructureSums structure_sums(const GlBuffer& img, int w, int h, const RectI& r);
    IntensitySums intensity_sums(const GlBuffer& drr, const GlBuffer& proj, int w, int h, const RectI& exclude);
    // big is (w + 2) x (h + 2), drr w x h.
    AlignmentSums alignment_sums(const GlBuffer& big, const GlBuffer& drr, int w, int h, const IntensityModel& m,
                                 const RectI& exclude);

private:
    void run_pixels(const GlProgram& p, int w, int h, const char* what);
    void run_sums(const GlProgram& p, const char* what, double* out, int count);
    GlContext& ctx_;
    GlProgram crop_prog_, down_prog_, subtract_prog_, histeq_prog_;
    GlProgram centroid_prog_, structure_prog_, intensity_stats_prog_, intensity_prog_, alignment_prog_;
    GlBuffer result_, stats_;  // sums back to the host; totals passed between dispatches
};

}  // namespace lt
