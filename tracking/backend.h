// The compute stages the tracker needs, behind one interface. The tracker's logic
// (window choice, prediction, recovery, peaks, centroids) exists once, in tracker.cpp;
// a backend only computes. The CPU backend is the reference the GL backend is tested against.
#pragma once
#include <memory>
#include <string>

#include "core/geometry.h"
#include "core/image.h"
#include "renderer/scene.h"

namespace lt {

struct NccPeak {
    bool valid = false;          // false: no candidate position, or every candidate flat
    bool flat_template = false;  // template has no variance: CC reported as 0, never NaN / 1
    int x = 0, y = 0;            // best top-left position, in target pixels
    double cc = 0.0;             // NCC at (x, y)
    glm::dvec2 subpixel{0.0};    // refined top-left position (sub-pixel peak fit)
    double second_cc = 0.0;      // best CC outside `exclusion_px` of the peak (ambiguity)
};

class ComputeBackend {
public:
    virtual ~ComputeBackend() = default;
    virtual std::string name() const = 0;

    // Line integrals of the scene volume `mode` over `roi` of `view` (ROI-sized image).
    virtual ImageF render_drr(DrrMode mode, const ViewGeometry& view, const RectI& roi) = 0;

    // The image the next searches run on (GL: uploaded once, searched many times).
    virtual void set_target(const ImageF& target) = 0;

    // NCC of `templ` at every top-left position in `candidates` (target pixels; clipped so the
    // template fits inside the target; an EMPTY rect means every position: the full search).
    // Writes the map (clipped-candidates-sized, row-major) when asked. Semantics to match
    // (the CPU reference is tracking/ncc.h + find_peak): CC = 0 with a flag for a flat template
    // or window, never NaN or 1; `exclusion_px` is the radius around the best position outside
    // which second_cc (best other local maximum, -1 if none) is taken; subpixel from separable
    // 3-point parabolas. A GL backend may download its map and call find_peak() itself.
    virtual NccPeak search(const ImageF& templ, const RectI& candidates, double exclusion_px,
                           ImageF* map_out = nullptr) = 0;
};

}  // namespace lt
