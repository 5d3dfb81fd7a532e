// The two-stage tracker of the paper (IV.B-E), backend-agnostic: the logic lives here once,
// the ComputeBackend only computes (DRRs over ROIs, resampling, fits, NCC searches) where its images are.
//
// Per projection: project the label box -> tumour box T; tumour-only DRR over T (second
// template, its intensity-weighted centroid is the tumour position); matching window W of
// window_scale x T, placed among a few offsets where the tumour-free DRR has most 2D structure
// (structure-tensor min eigenvalue on a coarse DRR); first search of W over the projection around the prediction, full
// search at the start and as recovery; the found subregion (resampled at the sub-pixel shift)
// intensified against the DRR window; second search of T inside it, coarse-to-fine, sub-pixel.
#pragma once
#include <cstddef>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"
#include "renderer/drr_cpu.h"
#include "renderer/scene.h"
#include "tracking/anatomy_predictor.h"
#include "tracking/backend.h"
#include "tracking/breathing_reference.h"
#include "tracking/intensify.h"
#include "tracking/track_guard.h"

namespace lt {

// What a frame's position is worth (DESIGN.md: only ok and recovered are trusted). Text only
// where track.csv is written and read (app/track_csv.h).
enum class TrackStatus {
    Ok,         // found, and trusted
    Recovered,  // trusted, after a full first search or a re-acquisition of the tumour
    Weak,       // a position (or none) the tracker does not vouch for
    Lost,       // the track is lost: no trusted position
    NoTumor,    // the tumour does not project onto the detector (or its DRR is empty)
};

struct TrackerOptions {
    double window_scale = 2.0;       // matching window side / tumour box side (paper: 2-4); 2 measured best
    int search_radius_px = 10;       // first search: +- this around the prediction
    int box_margin_px = 3;           // added around the projected label box
    double motion_margin_mm = 20.0;  // tumour motion room (at the isocentre) kept inside the window on each
                                     // side of T (the window grows to hold it, within the detector); the
                                     // second search looks only there. Must cover the breathing amplitude.
    int placement_steps = 3;         // candidate offsets per axis
    int placement_binning = 4;       // coarse DRR used to score placements
    double full_search_mm = 40.0;    // a full first search looks for anatomy shifts up to this far from the
                                     // plan (at the isocentre): the setup error plus the breathing of the
                                     // window's anatomy; 0: over the whole detector
    double recover_below_cc = 0.5;   // first-search peak weaker than this -> full search
    double ambiguity_margin = 0.02;  // second peak within this of the best -> full search (1st search), weak (2nd)
    double weak_second_cc = 0.3;     // second-search peak below this -> status "weak"
    int prediction_history = 15;     // anatomy prediction: median of this many recent shifts
    Intensification intensification = Intensification::FitSubtract;
    bool refine_alignment = true;    // Gauss-Newton anatomy alignment outside the tumour box
    int passes = 2;                  // intensify + second search, re-excluding the found tumour
    bool local_fit = true;           // intensify only the second search's region (corridor + template)
    bool local_anatomy = true;       // ... and take the anatomy shift there, where that region is smaller
                                     // than the matching window (window scale 3-4): the window finds the
                                     // anatomy, the tumour's neighbourhood says how it moved
    bool breathing_reference = true; // subtract a reference whose soft anatomy follows the breathing seen in
                                     // the projection, the rest kept still (tracking/breathing_reference.h);
                                     // needs the scene's breathing volume
    bool breathing_choose = true;    // ... and keep the static reference where its second-search peak is higher
    bool breathing_every_pass = false;  // ... on every pass, not only the last
    bool follow_tumor = true;        // centre window and corridor on the last trusted tumour position,
                                     // within the allowed region (planned position + motion margin)
    int reacquire_after = 3;         // this many untrusted frames in a row: search again from the planned
                                     // position over the whole allowed region (status lost until found)
    double anatomy_tolerance_mm = 3.0;  // a constrained first search's shift may differ from the prediction
                                        // by this (at the isocentre) and be trusted
    GuardOptions guard;              // neighbour and 3D-model agreement (tracking/track_guard.h)
    bool keep_images = false;        // fill TrackResult's images (workstation, debugging)
};

struct StageTimes {
    double drr_s = 0.0, first_search_s = 0.0, intensify_s = 0.0, second_search_s = 0.0;
    double total() const { return drr_s + first_search_s + intensify_s + second_search_s; }
};

struct TrackResult {
    std::size_t index = 0;
    double angle_deg = 0.0;
    double u_px = 0.0, v_px = 0.0;   // tracked tumour centroid (detector pixels); NaN when nothing was found
    double cc_first = 0.0, cc_second = 0.0;
    double second_peak_first = -1.0; // ambiguity of the first search
    bool second_ambiguous = false;   // the second search had a rival peak within ambiguity_margin (status weak)
    bool rejected = false;           // not reported: outside the allowed region, or the evidence is against it
    double model_distance = 0.0;     // the ray's distance from the running 3D estimate, in spreads (0: no model yet)
    double peak_significance = 0.0;  // the second search's peak against its corridor's map (PeakEvidence)
    double peak_uncertainty_mm = 0.0;// ... and how sure its position is, at the isocentre
    TrackStatus status = TrackStatus::NoTumor;
    RectI first;                     // matching window as found on the projection
    RectI second;                    // tumour box as found on the projection
    RectI tumor_box;                 // projected label box (planning position)
    RectI window_drr;                // matching window's place on the DRR
    int window_choice = 0;           // index of the chosen placement (row-major over steps^2)
    double window_score = 0.0;       // its structure score (min eigenvalue of the coarse DRR's structure tensor)
    int motion_room_px[2] = {0, 0};  // tumour motion room kept around T inside the window (u, v)
    bool full_search = false;        // first search ran over the whole projection
    glm::dvec2 anatomy_shift_px{0.0};// found W position - W on the DRR
    glm::dvec2 tumor_shift_px{0.0};  // found T position - T on the DRR
    glm::dvec2 centroid_drr_px{0.0}; // tumour-only DRR centroid (planning position)
    glm::dvec2 breathing_shift_px{0.0};  // the reference's soft-anatomy displacement (last pass; 0: static)
    StageTimes times;
    // With TrackerOptions::keep_images: the matching-window DRR, the tumour template and the
    // intensified subregion the second search ran on (window-sized).
    ImageF window_image, tumor_template, intensified;
};

// A view with pixels `binning` times larger whose pixel C centres on fine pixel
// binning·C + (binning-1)/2 (for cheap coarse DRRs).
ViewGeometry binned_view(const ViewGeometry& view, int binning);

// The DRR method the tracker uses unless told ("auto"), by measurement (docs/benchmarks.md
// "## track"): trilinear for coarse CTs (a sampled continuous body, not voxel boxes: 2x fewer
// misses on a 3.6 mm CT), exact for fine ones (same accuracy at 0.9 mm, ~3x faster).
DrrMethod default_tracking_drr_method(const GridGeometry& ct);

// Detector rectangle covering the projected corners of the scene's label box, plus margin,
// clipped to the detector (empty when it misses the detector).
RectI projected_tumor_box(const Scene& scene, const ViewGeometry& view, int margin_px);

class Tracker {
public:
    Tracker(ComputeBackend& backend, const Scene& scene, const CbctGeometry& geometry, TrackerOptions opts = {});

    // Tracks projection `index` of the geometry. Projections are expected in acquisition
    // order: the prediction comes from the previous result.
    TrackResult track(std::size_t index, const ImageF& projection);
    // Makes the next projection start with a full search (as after a miss).
    void force_full_search() { lost_ = true; }
    const TrackerOptions& options() const { return opts_; }

private:
    struct Frame;       // one projection's boxes, windows and images (tracker.cpp)
    struct TumorPeak;   // the second search's answer

    // The stages of the README's data flow, in order.
    bool place_window(Frame& f, TrackResult& r);
    std::size_t choose_placement(const Frame& f, TrackResult& r, const std::vector<int>& xs, const std::vector<int>& ys);
    NccPeak first_search(Frame& f, TrackResult& r);
    RectI full_search_candidates(const Frame& f, const RectI& all) const;
    glm::dvec2 local_anatomy_shift(const Frame& f, glm::dvec2 s, const RectI& region, const BackendImage& region_drr);
    glm::dvec2 align_anatomy(const Frame& f, glm::dvec2 s, const RectI& exclude, int pass, bool local,
                             const RectI& region, const BackendImage& region_drr);
    BackendImage breathing_window(Frame& f, TrackResult& r, glm::dvec2 s, const RectI& region, const RectI& exclude,
                                  glm::dvec2 start);
    BackendImage intensify_region(const Frame& f, glm::dvec2 s, const RectI& region, const RectI& exclude,
                                  const BackendImage& reference);
    TumorPeak second_search(Frame& f, const BackendImage& intensified, const RectI& region, bool want_map);
    RectI second_corridor(const Frame& f, const RectI& region) const;
    ImageF corridor_map(const Frame& f, const BackendImage& intensified, const RectI& region);
    TumorPeak find_tumor(Frame& f, TrackResult& r, glm::dvec2& s);  // intensify + second search, all passes
    struct Evidence;    // what a found position is checked against
    Evidence check(const Frame& f, TrackResult& r, const TumorPeak& found, glm::dvec2 s);
    void predict(const Frame& f, const TrackResult& r, glm::dvec2 s, bool first_weak, const Evidence& e, bool trusted);
    void miss(bool search_all);
    void reacquire();
    // A run of untrusted frames long enough that the tumour is searched for again from the plan
    // (reacquire), until a frame is trusted.
    bool reacquiring() const { return untrusted_run_ >= opts_.reacquire_after; }
    TrackStatus untrusted_status() const { return reacquiring() ? TrackStatus::Lost : TrackStatus::Weak; }

    // A rival peak about as good as the best: the place is not sure.
    bool is_ambiguous(double best_cc, double rival_cc) const { return rival_cc > best_cc - opts_.ambiguity_margin; }
    bool is_ambiguous(const NccPeak& p) const { return is_ambiguous(p.cc, p.second_cc); }

    ComputeBackend& backend_;
    const Scene& scene_;
    const CbctGeometry& geometry_;
    TrackerOptions opts_;
    bool lost_ = true;                     // the anatomy is not known: the first search searches everything
    bool started_ = false;                 // a first projection has been tracked
    AnatomyPredictor anatomy_;
    glm::dvec2 predicted_tumor_px{0.0};    // tumour shift relative to the anatomy
    TrackGuard guard_;
    int untrusted_run_ = 0;                // frames since the last trusted one
    glm::dvec2 last_breathing_px_{0.0};    // the last frame's fitted lung displacement (a start for the next fit)
};

}  // namespace lt
