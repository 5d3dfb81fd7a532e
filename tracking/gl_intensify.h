// Tumour intensification on the GPU (the same results as tracking/intensify.h): rank-based
// histogram equalisation, the least-squares intensity fit and the subtraction, as compute passes
// that keep intermediate images on the GPU.
#pragma once
#include "core/image.h"
#include "renderer/gl_program.h"
#include "renderer/gl_resources.h"
#include "tracking/intensify.h"

namespace lt {

class GlContext;

class GlIntensify {
public:
    explicit GlIntensify(GlContext& ctx);
    ImageF histogram_equalize(const ImageF& img);
    IntensityFit fit_intensity(const ImageF& drr, const ImageF& proj, const RectI& exclude = {});
    // As lt::intensify: proj and drr of one size (std::invalid_argument otherwise).
    ImageF intensify(const ImageF& proj, const ImageF& drr, Intensification variant, const RectI& exclude = {});

private:
    GlBuffer upload(const ImageF& img);
    void histeq(const GlBuffer& src, const GlBuffer& dst, int n);
    void fit(const GlBuffer& drr, const GlBuffer& proj, int w, int h, const RectI& exclude);
    GlContext& ctx_;
    GlProgram histeq_prog_, fit_prog_, subtract_prog_;
    GlBuffer fit_;
};

}  // namespace lt
