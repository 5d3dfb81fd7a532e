// Evidence for a tracked position beyond the frame's own CCs (issue #18): the allowed region
// (the planned position plus the motion margin), agreement with the last trusted neighbour in
// time, and agreement with a running 3D estimate of where the tumour is, relative to the
// anatomy: the mean and per-axis spread of the points nearest to the recent trusted rays. A ray
// passing many spreads from the mean is an outlier. Small and internal to the tracker; the 3D
// trajectory the tool reports is estimated elsewhere.
#pragma once
#include <cstddef>
#include <deque>
#include <vector>

#include <glm/glm.hpp>

#include "core/image.h"

namespace lt {

// How well the second search's peak stands out from everything else the tumour template
// matches in the region it searched (its NCC map), issue #18's evidence that does not depend
// on the anatomy having been subtracted well. Both are the frame's own, but self-normalised:
// NCC is invariant to the projection's gain and offset, and the map's background (its mean
// and spread away from the peak) is measured on the same frame, so neither depends on dose,
// detector, intensification or tumour size.
struct PeakEvidence {
    bool valid = false;         // the peak is inside the map (its curvature measurable) and positive
    bool best = false;          // no entry farther than a pixel from the peak matches better
    bool background = false;    // enough background to measure the peak against (else the next two are 0)
    double significance = 0.0;  // (peak - background mean) / background spread
    double uncertainty_mm = 0.0;// the peak's displacement background fluctuations of that spread could cause,
                                // given the peak's curvature: spread / sqrt(peak * curvature), u and v in
                                // quadrature, at the isocentre
};

// `map`: NCC per candidate position (detector pixels); `peak`: the peak's entry; entries within
// `exclusion_px` of it are the peak's own, the rest its background (mean and spread).
PeakEvidence peak_evidence(const ImageF& map, glm::ivec2 peak, double exclusion_px, double mm_per_px);

struct GuardOptions {
    double neighbour_mm = 5.0;        // a trusted neighbour's relative position may differ by this (at the isocentre)
    double max_speed_mm_s = 40.0;     // ... or by this speed times the time between them,
    double max_step_mm = 25.0;        // but never more than this (a breathing excursion, peak to peak)
    double model_sigmas = 4.0;        // a ray farther than this many spreads from the mean is an outlier
    double model_floor_mm = 1.0;      // smallest spread per axis (measurement noise; a still axis)
    int model_min_rays = 10;          // the model speaks only after this many trusted rays ...
    double model_min_span_s = 8.0;    // ... over at least this time (two breathing cycles), when times are known
    int model_history = 400;          // rays kept (the most recent)
    // The second search's peak (PeakEvidence) must be its corridor's best match and this sure of
    // its position, at the isocentre. Measured on the realistic, rotation-only, breathing-anatomy,
    // random-setup-error, low-dose, fast-breathing, near-spine and plain small phantoms, 15 series
    // (docs/benchmarks.md "Honest ok"); infinity turns the check off.
    double max_peak_uncertainty_mm = 1.7;
    // An untrusted frame still reports its position (weak / lost), unless the evidence is
    // against it: then it is rejected (no position), like one outside the allowed region. A peak
    // whose position uncertainty is more than twice the 2 mm success criterion, or a ray this many
    // spreads from the 3D model (three times model_sigmas), is no measurement of the tumour: on the
    // realistic small phantom (seeds 1-4, every knob) such untrusted frames were within 2 mm in 9
    // of 137 and 0 of 19 cases, up to 42 mm off (docs/benchmarks.md "Every knob"); also one farther than
    // max_step_mm from the last trusted position (within_reach). Infinity: always report.
    double report_max_uncertainty_mm = 4.0;
    double report_model_sigmas = 12.0;
};

class TrackGuard {
public:
    TrackGuard(glm::dvec3 planned_mm, GuardOptions o = {}) : planned_mm_(planned_mm), o_(o) {}

    // The relative position (px, tumour shift minus anatomy shift) agrees with the last trusted
    // one, given mm_per_px at the isocentre and the frame's time (true when there is none).
    bool agrees_with_neighbour(glm::dvec2 rel_px, double time_s, double mm_per_px) const;
    // The relative position is within one breathing excursion (max_step_mm) of the last trusted
    // one (of the plan before any), also after a re-acquisition forgot the neighbour: the bound
    // on what an untrusted frame may still report when the 3D model cannot speak yet.
    bool within_reach(glm::dvec2 rel_px, double mm_per_px) const;
    // Mahalanobis distance (in spreads) of the ray from the 3D mean; 0 while the model is not ready.
    double model_distance(const glm::dvec3& origin_mm, const glm::dvec3& direction) const;
    bool agrees_with_model(const glm::dvec3& origin_mm, const glm::dvec3& direction) const {
        return !(model_distance(origin_mm, direction) > o_.model_sigmas);
    }
    bool model_ready() const;

    // A trusted frame: its relative position and the ray through it.
    void accept(glm::dvec2 rel_px, double time_s, const glm::dvec3& origin_mm, const glm::dvec3& direction);
    // Re-acquisition: the next frame has no neighbour to agree with.
    void forget_neighbour() { has_neighbour_ = false; }

    glm::dvec3 mean_mm() const { return mean_; }
    glm::dvec3 sd_mm() const { return glm::sqrt(var_); }

private:
    struct Ray {
        glm::dvec3 a, d;  // origin, unit direction
        double time_s;
    };
    void fit();
    bool fit_once(const std::vector<bool>& use);
    double distance(const glm::dvec3& origin_mm, const glm::dvec3& direction) const;  // spreads, model ready or not

    glm::dvec3 planned_mm_;
    GuardOptions o_;
    bool has_neighbour_ = false;
    glm::dvec2 last_rel_px_{0.0};  // the plan until a frame is trusted
    double last_time_s_ = 0.0;
    std::deque<Ray> rays_;
    glm::dvec3 mean_{0.0}, var_{0.0};
};

}  // namespace lt
