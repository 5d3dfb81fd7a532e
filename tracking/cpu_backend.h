// The reference ComputeBackend: DRRs by renderer/drr_cpu.h over the ROI only, NCC by
// tracking/ncc.h (double SAT + direct / Fourier numerator, or OpenCV as a second opinion).
#pragma once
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
    explicit CpuBackend(const Scene& scene, CpuBackendOptions opts = {}) : scene_(scene), opts_(opts) {}
    std::string name() const override { return "cpu"; }
    ImageF render_drr(DrrMode mode, const ViewGeometry& view, const RectI& roi) override;
    void set_target(const ImageF& target) override { target_ = target; }
    NccPeak search(const ImageF& templ, const RectI& candidates, double exclusion_px, ImageF* map_out = nullptr) override;

private:
    const Scene& scene_;
    CpuBackendOptions opts_;
    ImageF target_;
};

}  // namespace lt
