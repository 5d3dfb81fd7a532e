#include "tracking/gl_backend.h"

#include "core/errors.h"
#include "renderer/gl_drr.h"

namespace lt {
namespace {

class GlBackend final : public ComputeBackend {
public:
    GlBackend(const Scene& scene, GlContext& ctx, const GlBackendOptions& opts, std::unique_ptr<GlContext> owned)
        : owned_(std::move(owned)), ctx_(ctx), opts_(opts), drr_(ctx), ncc_(ctx),
          full_(scene.full), tumor_free_(scene.tumor_free), tumor_only_(scene.tumor_only) {
        ctx_.check("GL backend: scene upload");
    }

    std::string name() const override { return "gl (" + ctx_.info().renderer + ")"; }

    ImageF render_drr(DrrMode mode, const ViewGeometry& view, const RectI& roi) override {
        const GlVolume& v = mode == DrrMode::Full ? full_ : mode == DrrMode::TumorFree ? tumor_free_ : tumor_only_;
        if (opts_.drr_method == GlDrrMethod::Slices) return drr_.slices(v, view, roi);
        if (opts_.drr_method == GlDrrMethod::Exact) return drr_.exact(v, view, roi);
        GlRaymarchOptions o;
        o.step_vox = opts_.step_vox;
        o.roi = roi;
        return drr_.raymarch(v, view, o);
    }

    void set_target(const ImageF& target) override { ncc_.set_target(target); }

    NccPeak search(const ImageF& templ, const RectI& candidates, double exclusion_px, ImageF* map_out) override {
        if (!map_out) return ncc_.search(templ, candidates, exclusion_px, opts_.ncc, nullptr);
        NccMap m;
        const NccPeak p = ncc_.search(templ, candidates, exclusion_px, opts_.ncc, &m);
        *map_out = ImageF(m.width, m.height, 0.0f);
        for (std::size_t i = 0; i < m.cc.size(); ++i) map_out->px[i] = float(m.cc[i]);
        return p;
    }

private:
    std::unique_ptr<GlContext> owned_;  // declared first: destroyed last, after the GL objects
    GlContext& ctx_;
    GlBackendOptions opts_;
    GlDrr drr_;
    GlNcc ncc_;
    GlVolume full_, tumor_free_, tumor_only_;
};

}  // namespace

std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, GlContext& ctx, const GlBackendOptions& opts) {
    if (!(opts.step_vox >= 1e-3 && opts.step_vox <= 8.0))
        throw UsageError("GL DRR step " + std::to_string(opts.step_vox) + " voxels: must be in [0.001, 8]");
    return std::make_unique<GlBackend>(scene, ctx, opts, nullptr);
}

std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, const GlBackendOptions& opts) {
    auto ctx = GlContext::create_headless();
    GlContext& ref = *ctx;
    if (!(opts.step_vox >= 1e-3 && opts.step_vox <= 8.0))
        throw UsageError("GL DRR step " + std::to_string(opts.step_vox) + " voxels: must be in [0.001, 8]");
    return std::make_unique<GlBackend>(scene, ref, opts, std::move(ctx));
}

}  // namespace lt
