// The compute stages the tracker needs, behind one interface. The tracker's logic
// (window choice, prediction, recovery, peaks, centroids) exists once, in tracker.cpp, as a
// composition of these operations; a backend only computes, where its images live (the GL
// backend keeps them on the GPU: the projection goes up once, sums and peaks come back).
// The CPU backend is the reference the GL backend is tested against.
#pragma once
#include <memory>
#include <string>

#include "core/geometry.h"
#include "core/image.h"
#include "renderer/scene.h"
#include "tracking/image_ops.h"
#include "tracking/intensify.h"
#include "tracking/ncc.h"

namespace lt {

// An image owned by a backend (CPU memory or a GPU buffer). Valid until the backend's next
// release_images(); ids are never reused, so a stale handle is refused, not misread.
struct BackendImage {
    long id = -1;
    int width = 0, height = 0;
    bool empty() const { return id < 0 || width <= 0 || height <= 0; }
};

class ComputeBackend {
public:
    virtual ~ComputeBackend() = default;
    virtual std::string name() const = 0;

    // Frees every image (the tracker calls it at the start of each projection).
    virtual void release_images() = 0;
    virtual BackendImage upload(const ImageF& img) = 0;
    virtual ImageF download(const BackendImage& img) = 0;

    // Line integrals of the scene volume `mode` over `roi` of `view` (ROI-sized image).
    virtual BackendImage render_drr(DrrMode mode, const ViewGeometry& view, const RectI& roi) = 0;

    // The operations of tracking/image_ops.h and tracking/intensify.h, same semantics.
    virtual BackendImage crop_bilinear(const BackendImage& src, double x0, double y0, int w, int h) = 0;
    virtual BackendImage downsample2(const BackendImage& src) = 0;
    virtual BackendImage histogram_equalize(const BackendImage& src) = 0;
    virtual BackendImage subtract_model(const BackendImage& proj, const BackendImage& drr, const IntensityModel& m) = 0;
    virtual CentroidSums centroid_sums(const BackendImage& img) = 0;
    virtual StructureSums structure_sums(const BackendImage& img, const RectI& r) = 0;
    virtual IntensitySums intensity_sums(const BackendImage& drr, const BackendImage& proj, const RectI& exclude) = 0;
    virtual AlignmentSums alignment_sums(const BackendImage& big, const BackendImage& drr, const IntensityModel& m,
                                         const RectI& exclude) = 0;

    // NCC of `templ` over `target` at every top-left position in `candidates` (target pixels;
    // clipped so the template fits inside the target; an EMPTY rect means every position: the
    // full search). Writes the map (clipped-candidates-sized, row-major) when asked. Semantics
    // to match (the CPU reference is tracking/ncc.h + find_peak): CC = 0 with a flag for a flat
    // template or window, never NaN or 1; `exclusion_px` is the radius around the best position
    // outside which second_cc (best other local maximum, -1 if none) is taken.
    virtual NccPeak search(const BackendImage& templ, const BackendImage& target, const RectI& candidates,
                           double exclusion_px, ImageF* map_out = nullptr) = 0;

    // Conveniences for callers holding host images (tests, the bench, the view).
    ImageF render_drr_image(DrrMode mode, const ViewGeometry& view, const RectI& roi) {
        return download(render_drr(mode, view, roi));
    }
    NccPeak search_images(const ImageF& templ, const ImageF& target, const RectI& candidates, double exclusion_px,
                          ImageF* map_out = nullptr) {
        return search(upload(templ), upload(target), candidates, exclusion_px, map_out);
    }
};

// Intensification (tracking/intensify.h) composed of the backend's operations, on its images:
// proj and drr have the same size (the matching window); the result too. `exclude` is left out
// of the fits. The one composition of the variants (the ImageF form runs it on a CpuBackend).
BackendImage intensify(ComputeBackend& backend, const BackendImage& proj, const BackendImage& drr,
                       Intensification variant, const RectI& exclude = {});

}  // namespace lt
