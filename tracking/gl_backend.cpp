#define GL_GLEXT_PROTOTYPES
#include "tracking/gl_backend.h"

#include <GL/glcorearb.h>

#include <map>
#include <stdexcept>
#include <vector>

#include "core/errors.h"
#include "renderer/gl_drr.h"
#include "tracking/gl_image_ops.h"

namespace lt {
namespace {

class GlBackend final : public ComputeBackend {
public:
    GlBackend(const Scene& scene, GlContext& ctx, const GlBackendOptions& opts, std::unique_ptr<GlContext> owned)
        : owned_(std::move(owned)), ctx_(ctx), opts_(opts), drr_(ctx), ncc_(ctx), ops_(ctx),
          full_(scene.full), tumor_free_(scene.tumor_free), tumor_only_(scene.tumor_only),
          breathing_(scene.breathing.built() ? GlVolume(scene.breathing) : GlVolume()), breathing_built_(scene.breathing.built()) {
        ctx_.check("GL backend: scene upload");
    }

    std::string name() const override { return "gl (" + ctx_.info().renderer + ")"; }

    void release_images() override {
        for (auto& [id, slot] : images_) free_.push_back(std::move(slot));
        images_.clear();
        target_id_ = -1;
    }

    BackendImage upload(const ImageF& img) override {
        const BackendImage h = make(img.width, img.height);
        if (!img.px.empty()) glNamedBufferSubData(buf(h).id(), 0, GLsizeiptr(img.px.size() * sizeof(float)), img.px.data());
        return h;
    }

    ImageF download(const BackendImage& img) override {
        const GlBuffer& b = buf(img);
        ImageF out(img.width, img.height);
        if (!out.px.empty()) read_buffer(b, 0, out.px.size() * sizeof(float), out.px.data());
        return out;
    }

    BackendImage render_drr(DrrMode mode, const ViewGeometry& view, const RectI& roi) override {
        if (mode == DrrMode::Breathing && !breathing_built_) throw std::logic_error("GL backend: the scene has no breathing volume");
        const GlVolume& v = mode == DrrMode::Full        ? full_
                            : mode == DrrMode::TumorFree ? tumor_free_
                            : mode == DrrMode::TumorOnly ? tumor_only_
                                                         : breathing_;
        DrrOptions o;
        o.method = opts_.drr_method;
        o.step_vox = opts_.step_vox;
        o.roi = roi;
        const GlBuffer* out = &drr_.render_to_gpu(v, view, o);
        // The pass's buffer is reused by the next pass: the image gets its own copy (on the GPU).
        const RectI r = roi.empty() ? RectI{0, 0, view.cols, view.rows} : roi;
        const BackendImage h = make(r.w, r.h);
        const std::size_t bytes = std::size_t(r.w) * std::size_t(r.h) * sizeof(float);
        if (bytes) glCopyNamedBufferSubData(out->id(), buf(h).id(), 0, 0, GLsizeiptr(bytes));
        return h;
    }

    BackendImage crop_bilinear(const BackendImage& src, double x0, double y0, int w, int h) override {
        if (src.empty() || w < 0 || h < 0) throw std::invalid_argument("crop_bilinear: empty source or negative size");
        const BackendImage d = make(w, h);
        ops_.crop_bilinear(buf(src), src.width, src.height, x0, y0, w, h, buf(d));
        return d;
    }

    BackendImage downsample2(const BackendImage& src) override {
        const BackendImage d = make(src.width / 2, src.height / 2);
        ops_.downsample2(buf(src), src.width, src.height, buf(d));
        return d;
    }

    BackendImage histogram_equalize(const BackendImage& src) override {
        const BackendImage d = make(src.width, src.height);
        ops_.histogram_equalize(buf(src), src.width * src.height, buf(d));
        return d;
    }

    BackendImage subtract_model(const BackendImage& proj, const BackendImage& drr, const IntensityModel& m) override {
        same_size(proj, drr, "subtract_model");
        const BackendImage d = make(proj.width, proj.height);
        ops_.subtract_model(buf(proj), buf(drr), proj.width, proj.height, m, buf(d));
        return d;
    }

    CentroidSums centroid_sums(const BackendImage& img) override {
        return ops_.centroid_sums(buf(img), img.width, img.height);
    }

    StructureSums structure_sums(const BackendImage& img, const RectI& r) override {
        return ops_.structure_sums(buf(img), img.width, img.height, r);
    }

    IntensitySums intensity_sums(const BackendImage& drr, const BackendImage& proj, const RectI& exclude) override {
        same_size(drr, proj, "intensity_sums");
        return ops_.intensity_sums(buf(drr), buf(proj), drr.width, drr.height, exclude);
    }

    AlignmentSums alignment_sums(const BackendImage& big, const BackendImage& drr, const IntensityModel& m,
                                 const RectI& exclude) override {
        if (big.width != drr.width + 2 || big.height != drr.height + 2)
            throw std::invalid_argument("alignment_sums: the resampled projection must be the DRR plus one pixel around");
        return ops_.alignment_sums(buf(big), buf(drr), drr.width, drr.height, m, exclude);
    }

    NccPeak search(const BackendImage& templ, const BackendImage& target, const RectI& candidates, double exclusion_px,
                   ImageF* map_out) override {
        if (target.empty()) throw std::invalid_argument("search: empty target");
        if (target.id != target_id_) {  // the target's SATs are built once, for all its searches
            const CentroidSums s = ops_.centroid_sums(buf(target), target.width, target.height);
            ncc_.set_target_gpu(buf(target), target.width, target.height,
                                s.sum / (double(target.width) * double(target.height)));
            target_id_ = target.id;
        }
        NccMap m;
        const NccPeak p = templ.empty() ? NccPeak{false, false, 0, 0, 0.0, glm::dvec2(0.0), -1.0}
                                        : ncc_.search_gpu(buf(templ), templ.width, templ.height, candidates,
                                                          exclusion_px, opts_.ncc, map_out ? &m : nullptr);
        if (map_out) {
            *map_out = ImageF(m.width, m.height, 0.0f);
            for (std::size_t i = 0; i < m.cc.size(); ++i) map_out->px[i] = float(m.cc[i]);
        }
        return p;
    }

private:
    struct Slot {
        GlBuffer buffer;
        std::size_t capacity_bytes = 0;
        int width = 0, height = 0;
    };
    // A w x h image in a recycled buffer when one is large enough (per-projection images repeat).
    BackendImage make(int w, int h) {
        if (w < 0 || h < 0) throw std::invalid_argument("GL backend: negative image size");
        const std::size_t bytes = std::max<std::size_t>(std::size_t(w) * std::size_t(h) * sizeof(float), sizeof(float));
        std::size_t best = free_.size();
        for (std::size_t i = 0; i < free_.size(); ++i)
            if (free_[i].capacity_bytes >= bytes &&
                (best == free_.size() || free_[i].capacity_bytes < free_[best].capacity_bytes))
                best = i;
        Slot s;
        if (best < free_.size()) {
            s = std::move(free_[best]);
            free_.erase(free_.begin() + long(best));
        } else {
            s.buffer = make_buffer(bytes);
            s.capacity_bytes = bytes;
        }
        s.width = w;
        s.height = h;
        const BackendImage img{next_id_++, w, h};
        images_.emplace(img.id, std::move(s));
        return img;
    }
    const GlBuffer& buf(const BackendImage& img) const {
        const auto it = images_.find(img.id);
        if (it == images_.end()) throw std::invalid_argument("GL backend: image " + std::to_string(img.id) + " was released");
        return it->second.buffer;
    }
    static void same_size(const BackendImage& a, const BackendImage& b, const char* what) {
        if (a.width != b.width || a.height != b.height) throw std::invalid_argument(std::string(what) + ": image sizes differ");
    }

    std::unique_ptr<GlContext> owned_;  // declared first: destroyed last, after the GL objects
    GlContext& ctx_;
    GlBackendOptions opts_;
    GlDrr drr_;
    GlNcc ncc_;
    GlImageOps ops_;
    GlVolume full_, tumor_free_, tumor_only_, breathing_;
    bool breathing_built_ = false;
    std::map<long, Slot> images_;
    std::vector<Slot> free_;  // released images' buffers, reused by size
    long next_id_ = 0;
    long target_id_ = -1;  // the image GlNcc holds SATs of
};

}  // namespace

std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, GlContext& ctx, const GlBackendOptions& opts) {
    check_gl_compute_enabled();  // as create_headless: the view's window context computes too
    check_drr_step(opts.step_vox);
    return std::make_unique<GlBackend>(scene, ctx, opts, nullptr);
}

std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, const GlBackendOptions& opts) {
    auto ctx = GlContext::create_headless();
    GlContext& ref = *ctx;
    check_drr_step(opts.step_vox);
    return std::make_unique<GlBackend>(scene, ref, opts, std::move(ctx));
}

}  // namespace lt
