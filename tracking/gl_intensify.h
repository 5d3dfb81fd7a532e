// Tumour intensification on the GPU: rank-based histogram equalisation and the linear
// least-squares intensity fit exactly as tracking/intensify.h's histogram_equalize and
// fit_intensity, and the subtractions built on them, as compute passes that keep the
// intermediate images on the GPU. (The CPU FitSubtract variant has since moved to a
// quadratic + plane model, fit_intensity_model, which is not ported here.)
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
    // histeq(proj) - histeq(drr): lt::intensify(..., HisteqSubtract), the paper's variant.
    ImageF histeq_subtract(const ImageF& proj, const ImageF& drr);
    // proj - (a·drr + b) with (a, b) = fit_intensity(drr, proj, exclude); with `equalise_first`
    // both images are histogram-equalised before the fit. Same size required
    // (std::invalid_argument otherwise).
    ImageF subtract_linear_fit(const ImageF& proj, const ImageF& drr, const RectI& exclude = {}, bool equalise_first = false);

private:
    GlBuffer upload(const ImageF& img);
    void histeq(const GlBuffer& src, const GlBuffer& dst, int n);
    void fit(const GlBuffer& drr, const GlBuffer& proj, int w, int h, const RectI& exclude);
    ImageF run(const ImageF& proj, const ImageF& drr, bool equalise, bool use_fit, const RectI& exclude);
    GlContext& ctx_;
    GlProgram histeq_prog_, fit_prog_, subtract_prog_;
    GlBuffer fit_;
};

}  // namespace lt
