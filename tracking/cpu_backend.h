// The reference ComputeBackend: images in host memory, DRRs by renderer/drr_cpu.h over the ROI
// only, NCC by tracking/ncc.h (double SAT + direct / Fourier numerator, or OpenCV as a second
// opinion), the other operations by tracking/image_ops.h and tracking/intensify.h.
#pragma once
#include <map>

#include "renderer/drr_cpu.h"
#include "renderer/scene.h"
#include "tracking/backend.h"
#include "tracking/ncc.h"

namespace lt {

struct CpuBackendOptions {
    DrrOptions drr;                    // method, step, threads (roi is set per call)
    NccMethod ncc = NccMethod::Auto;
};

class CpuBackend : public ComputeBackend {
public:
    // Without a scene: image operations only (render_drr throws).
    CpuBackend() = default;
    explicit CpuBackend(const Scene& scene, CpuBackendOptions opts = {}) : scene_(&scene), opts_(opts) {}
    std::string name() const override { return "cpu"; }

    void release_images() override { images_.clear(); }
    BackendImage upload(const ImageF& img) override { return keep(ImageF(img)); }
    ImageF download(const BackendImage& img) override { return get(img); }
    BackendImage render_drr(DrrMode mode, const ViewGeometry& view, const RectI& roi) override {
        return keep(render(mode, view, roi));
    }
    BackendImage crop_bilinear(const BackendImage& src, double x0, double y0, int w, int h) override;
    BackendImage downsample2(const BackendImage& src) override;
    BackendImage histogram_equalize(const BackendImage& src) override;
    BackendImage subtract_model(const BackendImage& proj, const BackendImage& drr, const IntensityModel& m) override;
    CentroidSums centroid_sums(const BackendImage& img) override;
    StructureSums structure_sums(const BackendImage& img, const RectI& r) override;
    IntensitySums intensity_sums(const BackendImage& drr, const BackendImage& proj, const RectI& exclude) override;
    AlignmentSums alignment_sums(const BackendImage& big, const BackendImage& drr, const IntensityModel& m,
                                 const RectI& exclude) override;
    NccPeak search(const BackendImage& templ, const BackendImage& target, const RectI& candidates, double exclusion_px,
                   ImageF* map_out = nullptr) override;

protected:
    // The DRR itself (a test backend may draw an analytic scene instead).
    virtual ImageF render(DrrMode mode, const ViewGeometry& view, const RectI& roi);
    BackendImage keep(ImageF img);
    const ImageF& get(const BackendImage& img) const;  // std::invalid_argument for a stale or foreign handle

private:
    const Scene* scene_ = nullptr;
    CpuBackendOptions opts_;
    std::map<long, ImageF> images_;
    long next_id_ = 0;
};

}  // namespace lt
