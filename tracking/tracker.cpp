#include "tracking/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/errors.h"
#include "tracking/image_ops.h"

namespace lt {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Coarse-pixel rectangle covering a fine rectangle.
RectI coarse_rect(const RectI& r, int b) {
    const int x0 = r.x / b, y0 = r.y / b;
    const int x1 = (r.x + r.w + b - 1) / b, y1 = (r.y + r.h + b - 1) / b;
    return RectI{x0, y0, x1 - x0, y1 - y0};
}

// Placement score: the smaller eigenvalue of the mean structure tensor (Shi-Tomasi) of the
// coarse tumour-free DRR inside a placement, so the window is pinned in both directions; ribs
// alone (strong, but all horizontal) would leave the match free to slide along them.
double structure_score(const StructureSums& t) {
    if (!(t.n > 0.0)) return 0.0;
    const double sxx = t.sxx / t.n, sxy = t.sxy / t.n, syy = t.syy / t.n;
    const double half_trace = 0.5 * (sxx + syy), d = 0.5 * (sxx - syy);
    return half_trace - std::sqrt(d * d + sxy * sxy);
}

// Gauss-Newton refinement of the anatomy shift s (W's top-left + s on the projection) that
// minimises the intensity-model residual outside `exclude` (window pixels): the tumour is
// in the projection but not in the tumour-free DRR, so left in it would pull the match.
glm::dvec2 refine_alignment(ComputeBackend& be, const BackendImage& proj, const RectI& W, const BackendImage& drr,
                            glm::dvec2 s, const RectI& exclude, int iterations) {
    const glm::dvec2 start = s;
    for (int it = 0; it < iterations; ++it) {
        // one pixel of border for the central-difference gradients
        const BackendImage big = be.crop_bilinear(proj, W.x + s.x - 1, W.y + s.y - 1, W.w + 2, W.h + 2);
        const BackendImage sub = be.crop_bilinear(big, 1.0, 1.0, W.w, W.h);
        const IntensityModel m = solve_intensity_model(be.intensity_sums(drr, sub, exclude));
        if (!m.ok) break;
        const AlignmentSums a = be.alignment_sums(big, drr, m, exclude);
        const double det = a.hxx * a.hyy - a.hxy * a.hxy;
        if (!(det > 1e-12 * (a.hxx + a.hyy) * (a.hxx + a.hyy)) || !(det > 0.0)) break;
        glm::dvec2 step(-(a.hyy * a.bx - a.hxy * a.by) / det, -(a.hxx * a.by - a.hxy * a.bx) / det);
        const double len = glm::length(step);
        if (len > 1.0) step /= len;  // trust region: at most a pixel per step
        s += step;
        if (len < 0.01) break;
    }
    return glm::length(s - start) <= 3.0 ? s : start;  // a diverging refinement is not trusted
}

RectI expand(const RectI& r, int m) { return RectI{r.x - m, r.y - m, r.w + 2 * m, r.h + 2 * m}; }

// Top-left positions of the window along one axis: T (at t0p, size tsize) with `motion` room
// on both sides inside a window of wsize, `steps` of them spread over the freedom left,
// clipped to the detector.
std::vector<int> axis_positions(int t0p, int tsize, int wsize, int det, int motion, int steps) {
    const int lo = t0p + tsize + motion - wsize, hi = t0p - motion;
    std::vector<int> pos;
    const int n = hi > lo ? steps : 1;
    for (int k = 0; k < n; ++k) {
        const int p = n == 1 ? (lo + hi) / 2 : lo + int(std::lround(double(k) * (hi - lo) / (n - 1)));
        pos.push_back(std::clamp(p, 0, det - wsize));
    }
    return pos;
}

// A constrained search's peak on the border of its candidates (where the candidates could
// have gone on): the true peak may lie outside.
bool peak_at_border(const NccPeak& p, const RectI& cand, const RectI& all) {
    return p.valid && ((p.x == cand.x && cand.x > 0) || (p.x == cand.x + cand.w - 1 && cand.x + cand.w < all.w) ||
                       (p.y == cand.y && cand.y > 0) || (p.y == cand.y + cand.h - 1 && cand.y + cand.h < all.h));
}

// Target pixel of a search map's entry (0, 0): the candidates clipped to where the template fits.
glm::ivec2 map_origin(const RectI& cand, const BackendImage& target, const BackendImage& templ) {
    const RectI c = cand.intersect(RectI{0, 0, target.width - templ.width + 1, target.height - templ.height + 1});
    return {c.x, c.y};
}

// A first-stage search's exclusion radius around a peak (for its rival), for a w x h template.
double first_exclusion_px(int w, int h) { return std::max(3.0, 0.2 * std::min(w, h)); }

// The second search's exclusion radius around a peak (for its rival): half the template's side.
double second_exclusion_px(const RectI& T) { return std::max(2.0, 0.5 * std::min(T.w, T.h)); }

// Full-resolution candidates around a coarse (half-resolution) position.
RectI fine_box(int cx, int cy) { return RectI{2 * cx - 2, 2 * cy - 2, 6, 6}; }

}  // namespace

ViewGeometry binned_view(const ViewGeometry& view, int binning) {
    if (binning <= 1) return view;
    ViewGeometry v = view;
    v.cols = std::max(1, view.cols / binning);
    v.rows = std::max(1, view.rows / binning);
    v.pixel_u_mm = view.pixel_u_mm * binning;
    v.pixel_v_mm = view.pixel_v_mm * binning;
    const double half = 0.5 * (binning - 1);
    v.detector_centre_mm = view.pixel_to_world(binning * 0.5 * (v.cols - 1) + half, binning * 0.5 * (v.rows - 1) + half);
    return v;
}

DrrMethod default_tracking_drr_method(const GridGeometry& ct) {
    const glm::dvec3& sp = ct.spacing_mm;
    return std::max({sp.x, sp.y, sp.z}) >= 2.0 ? DrrMethod::Trilinear : DrrMethod::Exact;
}

RectI projected_tumor_box(const Scene& scene, const ViewGeometry& view, int margin_px) {
    if (scene.tumor_max[0] < scene.tumor_min[0]) return {};
    const GridGeometry& g = scene.full.mu.grid;
    double c0 = std::numeric_limits<double>::infinity(), r0 = c0, c1 = -c0, r1 = -c0;
    for (int corner = 0; corner < 8; ++corner) {
        glm::dvec3 ijk;
        for (int a = 0; a < 3; ++a) ijk[a] = (corner >> a) & 1 ? scene.tumor_max[a] + 0.5 : scene.tumor_min[a] - 0.5;
        glm::dvec2 cr;
        if (!view.project(g.index_to_world(ijk), cr)) return {};
        c0 = std::min(c0, cr.x);
        c1 = std::max(c1, cr.x);
        r0 = std::min(r0, cr.y);
        r1 = std::max(r1, cr.y);
    }
    if (!(c1 - c0 < 4.0 * view.cols && r1 - r0 < 4.0 * view.rows)) return {};  // absurd: source inside the box
    const int x0 = int(std::floor(c0)) - margin_px, y0 = int(std::floor(r0)) - margin_px;
    const int x1 = int(std::ceil(c1)) + 1 + margin_px, y1 = int(std::ceil(r1)) + 1 + margin_px;
    return RectI{x0, y0, x1 - x0, y1 - y0}.intersect(RectI{0, 0, view.cols, view.rows});
}

Tracker::Tracker(ComputeBackend& backend, const Scene& scene, const CbctGeometry& geometry, TrackerOptions opts)
    : backend_(backend), scene_(scene), geometry_(geometry), opts_(opts), anatomy_(opts.prediction_history),
      guard_(scene.tumor_centroid_mm, opts.guard) {
    if (!(opts_.window_scale >= 1.0)) throw UsageError("window scale must be at least 1");
    if (opts_.search_radius_px < 0) throw UsageError("search radius must not be negative");
    opts_.placement_steps = std::max(1, opts_.placement_steps);
    opts_.placement_binning = std::max(1, opts_.placement_binning);
}

struct Tracker::Frame {
    ViewGeometry view;
    RectI T;                  // projected label box (planning position)
    BackendImage tumor;       // tumour-only DRR over T: the second template
    BackendImage coarse_tumor;// the template at half resolution, made once
    int ww = 0, wh = 0;       // matching window size
    int room_u = 0, room_v = 0;  // tumour motion room kept around T inside the window
    RectI Tp;                 // T moved to where the tumour is expected (follow_tumor)
    RectI W;                  // matching window on the DRR
    BackendImage window;      // tumour-free DRR over W
    BackendImage proj;        // the projection
    ImageF still_host, soft_host;  // the window's static and breathing parts (breathing_reference)
    RectI corridor;           // where the tumour is expected: T's top-left positions (window pixels)
    RectI allowed;            // T's top-left positions the allowed region holds (window pixels)
    glm::dvec2 window_shift{0.0};  // the window's anatomy shift, what the anatomy prediction follows (with
                                   // local_anatomy the first search's; else the refined one)
    double time_s = 0.0;
};

struct Tracker::Evidence {
    bool inside = true;       // within the allowed region, not on its edge
    bool reportable = true;   // nothing says the position is not the tumour's (GuardOptions::report_*)
    bool neighbour = true;    // agrees with the last trusted frame
    bool model = true;        // agrees with the running 3D estimate
    bool anatomy = true;      // the anatomy shift agrees with its prediction (or a full search found it)
    bool peak = true;         // the tumour's peak stands out of its corridor's map and is sure (PeakEvidence)
    double model_distance = 0.0;
    bool all() const { return inside && neighbour && model && anatomy && peak; }
};

struct Tracker::TumorPeak {
    NccPeak peak;             // in the searched region's pixels
    bool ambiguous = false;   // another tumour-like peak about as good
    ImageF map;               // the corridor's full-resolution NCC map (last pass only)
    glm::ivec2 map_origin{0}; // region pixel of map entry (0, 0)
    glm::ivec2 map_peak{-1};  // the peak's entry in the map
};

// The placement (index into the row-major grid of xs x ys) with the most 2D structure on a
// coarse tumour-free DRR (ties: the one nearest the grid's centre).
std::size_t Tracker::choose_placement(const Frame& f, TrackResult& r, const std::vector<int>& xs,
                                      const std::vector<int>& ys) {
    std::vector<RectI> cands;
    RectI uni = RectI{xs[0], ys[0], f.ww, f.wh};
    for (int y : ys)
        for (int x : xs) {
            cands.push_back(RectI{x, y, f.ww, f.wh});
            const int ux0 = std::min(uni.x, x), uy0 = std::min(uni.y, y);
            const int ux1 = std::max(uni.x + uni.w, x + f.ww), uy1 = std::max(uni.y + uni.h, y + f.wh);
            uni = RectI{ux0, uy0, ux1 - ux0, uy1 - uy0};
        }
    std::size_t choice = cands.size() / 2;  // centre of the grid (or the only one)
    if (cands.size() < 2) return choice;
    const int b = opts_.placement_binning;
    const ViewGeometry cv = binned_view(f.view, b);
    const RectI cu = coarse_rect(uni, b).intersect(RectI{0, 0, cv.cols, cv.rows});
    if (cu.empty()) return choice;
    const BackendImage coarse = backend_.render_drr(DrrMode::TumorFree, cv, cu);
    double best = -1.0;
    const glm::dvec2 centre(cands[choice].x, cands[choice].y);
    for (std::size_t i = 0; i < cands.size(); ++i) {
        const RectI q = coarse_rect(cands[i], b).intersect(cu);
        const double e = structure_score(backend_.structure_sums(coarse, RectI{q.x - cu.x, q.y - cu.y, q.w, q.h}));
        const double dist = glm::length(glm::dvec2(cands[i].x, cands[i].y) - centre);
        const double best_dist = glm::length(glm::dvec2(cands[choice].x, cands[choice].y) - centre);
        if (e > best * (1.0 + 1e-9) || (std::abs(e - best) <= 1e-9 * best && dist < best_dist)) {
            best = e;
            choice = i;
        }
    }
    r.window_score = best;
    return choice;
}

// Tumour box and template, then the matching window: window_scale x T, T plus the motion room
// inside, placed among a few offsets where the tumour-free DRR has most 2D structure.
bool Tracker::place_window(Frame& f, TrackResult& r) {
    const ViewGeometry& view = f.view;
    f.T = projected_tumor_box(scene_, view, opts_.box_margin_px);
    const RectI& T = f.T;
    r.tumor_box = T;
    if (T.w < 2 || T.h < 2) return false;
    f.tumor = backend_.render_drr(DrrMode::TumorOnly, view, T);
    const CentroidSums cs = backend_.centroid_sums(f.tumor);
    if (!(cs.sum > 0.0)) return false;
    r.centroid_drr_px = glm::dvec2(T.x + cs.sx / cs.sum, T.y + cs.sy / cs.sum);

    // The window holds T plus the motion room on each side, and is at least window_scale x T.
    const double mm_to_px = view.sid_mm / view.sad_mm;
    const int motion_u = int(std::ceil(opts_.motion_margin_mm * mm_to_px / view.pixel_u_mm));
    const int motion_v = int(std::ceil(opts_.motion_margin_mm * mm_to_px / view.pixel_v_mm));
    f.ww = std::min(view.cols, std::max({T.w + 2, T.w + 2 * motion_u, int(std::lround(opts_.window_scale * T.w))}));
    f.wh = std::min(view.rows, std::max({T.h + 2, T.h + 2 * motion_v, int(std::lround(opts_.window_scale * T.h))}));
    f.room_u = std::min((f.ww - T.w) / 2, motion_u);
    f.room_v = std::min((f.wh - T.h) / 2, motion_v);
    r.motion_room_px[0] = f.room_u;
    r.motion_room_px[1] = f.room_v;
    // With follow_tumor the window and the corridor are centred on where the tumour was last
    // found (relative to the anatomy), so motion beyond the margin is followed frame to frame.
    const glm::ivec2 follow = opts_.follow_tumor ? glm::ivec2(int(std::lround(predicted_tumor_px.x)),
                                                             int(std::lround(predicted_tumor_px.y)))
                                                 : glm::ivec2(0);
    f.Tp = RectI{T.x + follow.x, T.y + follow.y, T.w, T.h};
    const std::vector<int> xs = axis_positions(f.Tp.x, f.Tp.w, f.ww, view.cols, f.room_u, opts_.placement_steps),
                           ys = axis_positions(f.Tp.y, f.Tp.h, f.wh, view.rows, f.room_v, opts_.placement_steps);
    const std::size_t choice = choose_placement(f, r, xs, ys);
    f.W = RectI{xs[choice % xs.size()], ys[choice / xs.size()], f.ww, f.wh};
    r.window_choice = int(choice);
    r.window_drr = f.W;
    f.window = backend_.render_drr(DrrMode::TumorFree, view, f.W);
    return true;
}

// A full first search's candidates: the window's positions within full_search_mm (at the
// isocentre) of the plan, clipped to the detector; every position when that is 0. On the clinical
// realistic series an unbounded re-acquisition matched a look-alike 95 mm away, and such far rivals
// within 0.02 of the right peak kept every later frame ambiguous, so the track never came back.
RectI Tracker::full_search_candidates(const Frame& f, const RectI& all) const {
    if (!(opts_.full_search_mm > 0.0)) return RectI{};
    const ViewGeometry& v = f.view;
    const double mm_to_px = v.sid_mm / v.sad_mm;
    const int ru = int(std::ceil(opts_.full_search_mm * mm_to_px / v.pixel_u_mm));
    const int rv = int(std::ceil(opts_.full_search_mm * mm_to_px / v.pixel_v_mm));
    const RectI cand = RectI{f.W.x - ru, f.W.y - rv, 2 * ru + 1, 2 * rv + 1}.intersect(all);
    return cand.empty() ? RectI{} : cand;
}

// First search: the matching window over the projection, constrained around the prediction;
// full search at the start, as recovery, and when the constrained peak is weak, ambiguous or
// on the border of its candidates.
NccPeak Tracker::first_search(Frame& f, TrackResult& r) {
    const double excl1 = first_exclusion_px(f.ww, f.wh);
    const RectI all{0, 0, f.view.cols - f.ww + 1, f.view.rows - f.wh + 1};
    bool full = lost_;
    NccPeak peak;
    if (!full) {
        const int R = opts_.search_radius_px;
        const glm::dvec2 pred = anatomy_.predicted_px();
        const int px = int(std::lround(pred.x)), py = int(std::lround(pred.y));
        const RectI cand = RectI{f.W.x + px - R, f.W.y + py - R, 2 * R + 1, 2 * R + 1}.intersect(all);
        if (!cand.empty()) peak = backend_.search(f.window, f.proj, cand, excl1);
        full = cand.empty() || !peak.valid || peak.cc < opts_.recover_below_cc || is_ambiguous(peak) ||
               peak_at_border(peak, cand, all);
    }
    if (full) {
        peak = backend_.search(f.window, f.proj, full_search_candidates(f, all), excl1);
        r.full_search = true;
    }
    return peak;
}

// The anatomy shift of the second search's region (the tumour's neighbourhood, window pixels)
// where it is smaller than the matching window: the region's tumour-free DRR searched within the
// search radius of the window's shift. A window larger than the neighbourhood (window scale 3-4)
// is matched mostly by anatomy that moves otherwise (diaphragm, heart, body outline): on the
// realistic small phantom its shift was up to 10 px off the tumour's surroundings.
glm::dvec2 Tracker::local_anatomy_shift(const Frame& f, glm::dvec2 s, const RectI& region, const BackendImage& region_drr) {
    const int R = opts_.search_radius_px;
    const RectI all{0, 0, f.view.cols - region.w + 1, f.view.rows - region.h + 1};
    const int x = f.W.x + region.x + int(std::lround(s.x)), y = f.W.y + region.y + int(std::lround(s.y));
    const RectI cand = RectI{x - R, y - R, 2 * R + 1, 2 * R + 1}.intersect(all);
    if (cand.empty()) return s;
    const NccPeak p = backend_.search(region_drr, f.proj, cand, first_exclusion_px(region.w, region.h));
    return p.valid ? p.subpixel - glm::dvec2(f.W.x + region.x, f.W.y + region.y) : s;
}

// Gauss-Newton anatomy alignment. Over the whole window, pass 1 leaves out everything the tumour
// may cover (when enough remains), later passes only the box where it was found. With
// `local`, over the region alone (region_drr: the window's DRR there), leaving out the found box,
// and only after pass 1 (the region is what the tumour may cover).
glm::dvec2 Tracker::align_anatomy(const Frame& f, glm::dvec2 s, const RectI& exclude, int pass, bool local,
                                  const RectI& region, const BackendImage& region_drr) {
    if (!opts_.refine_alignment) return s;
    if (local) {
        if (pass == 0) return s;
        const RectI Wr{f.W.x + region.x, f.W.y + region.y, region.w, region.h};
        return refine_alignment(backend_, f.proj, Wr, region_drr, s,
                                RectI{exclude.x - region.x, exclude.y - region.y, exclude.w, exclude.h}, 4);
    }
    const RectI& c = f.corridor;
    const RectI reach{c.x, c.y, c.w + f.T.w - 1, c.h + f.T.h - 1};
    const bool enough = double(f.ww) * f.wh - double(reach.w) * reach.h >= 0.3 * double(f.ww) * f.wh;
    if (pass > 0 || enough) s = refine_alignment(backend_, f.proj, f.W, f.window, s, pass > 0 ? exclude : reach, 4);
    return s;
}

// The breathing reference over `region` (window pixels): the tumour-free window's still part kept
// and its breathing part (the lungs) moved by the displacement the projection at anatomy shift s
// shows around the tumour (outside `exclude`; Gauss-Newton from zero and from `start`, the
// tumour's own displacement). Computed on the host from the backend's images.
BackendImage Tracker::breathing_window(Frame& f, TrackResult& r, glm::dvec2 s, const RectI& region,
                                       const RectI& exclude, glm::dvec2 start) {
    if (f.still_host.px.empty()) {
        // The breathing part at half resolution (a quarter of a DRR, of a sparse volume): what it
        // lacks of the lungs' finest detail stays in the still part, which is exact where the
        // displacement is zero.
        const ViewGeometry cv = binned_view(f.view, 2);
        const RectI cw = coarse_rect(f.W, 2).intersect(RectI{0, 0, cv.cols, cv.rows});
        const ImageF coarse = backend_.download(backend_.render_drr(DrrMode::Breathing, cv, cw));
        f.soft_host = upsample2(coarse, 0.5 * (f.W.x - 0.5) - cw.x, 0.5 * (f.W.y - 0.5) - cw.y, f.ww, f.wh);
        f.still_host = backend_.download(f.window);
        for (std::size_t i = 0; i < f.still_host.px.size(); ++i) f.still_host.px[i] -= f.soft_host.px[i];
    }
    const ImageF proj = backend_.download(backend_.crop_bilinear(f.proj, f.W.x + s.x, f.W.y + s.y, f.ww, f.wh));
    BreathingShiftOptions o;
    o.max_shift_px = std::max(f.room_u, f.room_v);
    std::vector<glm::dvec2> starts{start};
    if (r.breathing_shift_px != glm::dvec2(0.0)) starts.push_back(r.breathing_shift_px);  // the last pass's
    // The previous frame's: the lungs move smoothly from frame to frame, while the tumour's own
    // displacement is a poor start where the tumour was not found. Not where it is within a pixel
    // of zero or another start (the same descent: each start costs a Gauss-Newton run).
    const auto near = [&](glm::dvec2 a) { return glm::length(a - last_breathing_px_) < 1.0; };
    if (!near(glm::dvec2(0.0)) && std::none_of(starts.begin(), starts.end(), near)) starts.push_back(last_breathing_px_);
    const BreathingShift b = measure_breathing_shift(proj, f.still_host, f.soft_host, region, exclude, starts, o);
    r.breathing_shift_px = b.ok ? b.shift_px : glm::dvec2(0.0);
    last_breathing_px_ = r.breathing_shift_px;
    const ImageF ref = breathing_reference(f.still_host, f.soft_host, r.breathing_shift_px);
    return backend_.upload(crop_bilinear(ref, region.x, region.y, region.w, region.h));
}

// The projection's `region` (window pixels) at anatomy shift s, intensified against the
// reference over the region, the fit leaving out `exclude` (window pixels).
BackendImage Tracker::intensify_region(const Frame& f, glm::dvec2 s, const RectI& region, const RectI& exclude,
                                       const BackendImage& reference) {
    const BackendImage sub =
        backend_.crop_bilinear(f.proj, f.W.x + s.x + region.x, f.W.y + s.y + region.y, region.w, region.h);
    return intensify(backend_, sub, reference, opts_.intensification,
                     RectI{exclude.x - region.x, exclude.y - region.y, exclude.w, exclude.h});
}

// The second search's candidates in region pixels: the corridor, within the allowed region
// (bounded following: never beyond it).
RectI Tracker::second_corridor(const Frame& f, const RectI& region) const {
    const RectI search = f.corridor.intersect(f.allowed);
    return RectI{search.x - region.x, search.y - region.y, search.w, search.h};
}

// The full-resolution NCC map of the tumour template over the whole corridor (the status's
// evidence, PeakEvidence).
ImageF Tracker::corridor_map(const Frame& f, const BackendImage& intens, const RectI& region) {
    ImageF map;
    backend_.search(f.tumor, intens, second_corridor(f, region), second_exclusion_px(f.T), &map);
    return map;
}

// Second search: the tumour template inside the motion corridor of the intensified region,
// coarse (half resolution) then fine; the peak in region pixels.
Tracker::TumorPeak Tracker::second_search(Frame& f, const BackendImage& intens, const RectI& region, bool want_map) {
    const RectI& T = f.T;
    const double excl2 = second_exclusion_px(T);
    const RectI cor = second_corridor(f, region);
    TumorPeak out;
    NccPeak coarse_peak;
    RectI fine_cand = cor;
    if (T.w >= 8 && T.h >= 8) {
        const RectI cc{cor.x / 2, cor.y / 2, cor.w / 2 + 2, cor.h / 2 + 2};
        if (f.coarse_tumor.empty()) f.coarse_tumor = backend_.downsample2(f.tumor);
        coarse_peak = backend_.search(f.coarse_tumor, backend_.downsample2(intens), cc, 0.5 * excl2);
        if (coarse_peak.valid) fine_cand = fine_box(coarse_peak.x, coarse_peak.y).intersect(cor);
    }
    const bool whole = fine_cand.x == cor.x && fine_cand.y == cor.y && fine_cand.w == cor.w && fine_cand.h == cor.h;
    out.peak = backend_.search(f.tumor, intens, fine_cand, excl2, whole && want_map ? &out.map : nullptr);
    // The evidence for the status (PeakEvidence) is the corridor's full-resolution map: a coarse
    // map's background is a few hundred smoothed entries, too few to measure the peak against.
    if (want_map && !whole) out.map = corridor_map(f, intens, region);
    out.map_origin = map_origin(cor, intens, f.tumor);
    if (coarse_peak.valid && is_ambiguous(coarse_peak)) {
        // Two places matched about as well at half resolution: decide at full resolution,
        // and call the frame ambiguous when that cannot tell them apart either.
        NccPeak rival = backend_.search(f.tumor, intens, fine_box(coarse_peak.second_x, coarse_peak.second_y).intersect(cor), excl2);
        if (rival.valid && (!out.peak.valid || rival.cc > out.peak.cc)) std::swap(out.peak, rival);
        out.ambiguous = out.peak.valid && rival.valid && is_ambiguous(out.peak.cc, rival.cc);
    } else {
        // Without a coarse map the fine search covered the corridor and knows its rival.
        out.ambiguous = !coarse_peak.valid && out.peak.valid && is_ambiguous(out.peak);
    }
    return out;
}

// The found position against what it must agree with beyond its own CCs (issue #18): the
// allowed region (planned position + motion margin: a sphere, projected), the last trusted
// neighbour, the running 3D estimate, and for a constrained first search the anatomy's prediction.
Tracker::Evidence Tracker::check(const Frame& f, TrackResult& r, const TumorPeak& found, glm::dvec2 s) {
    const NccPeak& peak2 = found.peak;
    const ViewGeometry& v = f.view;
    const double mm_per_px = 0.5 * (v.pixel_u_mm + v.pixel_v_mm) * v.sad_mm / v.sid_mm;
    const glm::dvec2 rel = r.tumor_shift_px - s;  // the tumour relative to the anatomy
    Evidence e;
    const RectI& a = f.allowed;
    // A peak on (or a pixel from) the region's edge is where the search ran out of room: the
    // tumour may lie beyond it (the coarse-to-fine search can stop a pixel short).
    const bool on_edge = peak2.x <= a.x + 1 || peak2.x >= a.x + a.w - 2 || peak2.y <= a.y + 1 || peak2.y >= a.y + a.h - 2;
    // Both the tumour relative to the anatomy and its own shift from the planned projection
    // (anatomy + relative) stay inside the region: a wrong anatomy match (a full search may go
    // full_search_mm away) would otherwise carry the reported position with it.
    const auto within = [&](glm::dvec2 p) {
        const double qu = p.x / (f.room_u + 1.0), qv = p.y / (f.room_v + 1.0);
        return qu * qu + qv * qv <= 1.0;
    };
    e.inside = !on_edge && within(rel) && within(r.tumor_shift_px);
    e.neighbour = reacquiring() || guard_.agrees_with_neighbour(rel, f.time_s, mm_per_px);
    const Ray ray = v.ray_through(r.centroid_drr_px.x + rel.x, r.centroid_drr_px.y + rel.y);
    e.model_distance = guard_.model_distance(ray.origin_mm, ray.dir);
    e.model = !(e.model_distance > opts_.guard.model_sigmas);
    e.anatomy = r.full_search || !(glm::length(f.window_shift - anatomy_.predicted_px()) * mm_per_px > opts_.anatomy_tolerance_mm);
    // The peak's own disc: the second search's exclusion (half the template's side), or where the
    // corridor is too narrow to leave a background beyond it (a 10 mm margin), the peak's half
    // width (a quarter of the side).
    const double side = std::min(f.T.w, f.T.h);
    PeakEvidence pe = peak_evidence(found.map, found.map_peak, std::max(2.0, 0.5 * side), mm_per_px);
    if (pe.valid && !pe.background) pe = peak_evidence(found.map, found.map_peak, std::max(2.0, 0.25 * side), mm_per_px);
    r.peak_significance = pe.significance;
    r.peak_uncertainty_mm = pe.uncertainty_mm;
    e.peak = pe.valid && pe.best && !(pe.background && pe.uncertainty_mm > opts_.guard.max_peak_uncertainty_mm);
    e.reportable = !(pe.background && pe.uncertainty_mm > opts_.guard.report_max_uncertainty_mm) &&
                   !(e.model_distance > opts_.guard.report_model_sigmas) && guard_.within_reach(rel, mm_per_px);
    return e;
}

// The next frame's expectations, from trusted results only; after a run of untrusted frames,
// re-acquisition of the tumour: the corridor over the whole allowed region, no neighbour.
void Tracker::predict(const Frame& f, const TrackResult& r, glm::dvec2 s, bool first_weak, const Evidence& e,
                      bool trusted) {
    lost_ = first_weak;
    // The window's shift: what the first search looks for. A full search starts a new history
    // only where the tumour was then found and trusted (a real shift of the patient): a far
    // look-alike of the window (clinical realistic seed 1 at window scale 3: 25 mm off, found by
    // five full searches in a row, the tumour never) must not carry the constrained searches
    // after it; it joins the recent shifts, whose median it does not move.
    if (!first_weak && e.anatomy) {
        if (r.full_search && trusted) anatomy_.restart();
        anatomy_.add(f.window_shift);
    }
    untrusted_run_ = trusted ? 0 : untrusted_run_ + 1;
    if (trusted) {
        predicted_tumor_px = r.tumor_shift_px - s;
        const glm::dvec2 rel = predicted_tumor_px;
        const Ray ray = f.view.ray_through(r.centroid_drr_px.x + rel.x, r.centroid_drr_px.y + rel.y);
        guard_.accept(rel, f.time_s, ray.origin_mm, ray.dir);
    }
    if (reacquiring()) reacquire();
}

// A frame with no position to check (nothing to correlate, or no tumour peak).
void Tracker::miss(bool search_all) {
    lost_ = search_all;
    ++untrusted_run_;
    if (reacquiring()) reacquire();
}

// The tumour is searched for again from the plan. The anatomy is not: its first search stays
// constrained unless its own peak fails (first_search), since losing the tumour says nothing
// about the anatomy, and a full first search takes the window's best match anywhere within
// full_search_mm, which on the clinical realistic series was often a look-alike 25 mm away
// (seed 2, frames 247-251), beside which the tumour was rejected (docs/benchmarks.md "Losing the
// tumour is not losing the anatomy").
void Tracker::reacquire() {
    predicted_tumor_px = glm::dvec2(0.0);
    guard_.forget_neighbour();
}

// Intensify and second search, `passes` times. Pass 1: intensify at the first search's shift,
// the fit leaving out the predicted tumour box; find the tumour. Pass 2: align the anatomy
// outside the found tumour box (the tumour would pull it), intensify, search again. The peak
// comes back in window pixels; s is the refined anatomy shift.
Tracker::TumorPeak Tracker::find_tumor(Frame& f, TrackResult& r, glm::dvec2& s) {
    const RectI& T = f.T;
    RectI excluded = expand(RectI{T.x - f.W.x + int(std::lround(predicted_tumor_px.x)),
                                  T.y - f.W.y + int(std::lround(predicted_tumor_px.y)), T.w, T.h},
                            opts_.box_margin_px);
    f.corridor = RectI{f.Tp.x - f.W.x - f.room_u - 1, f.Tp.y - f.W.y - f.room_v - 1, 2 * f.room_u + 3, 2 * f.room_v + 3};
    f.allowed = RectI{T.x - f.W.x - f.room_u - 1, T.y - f.W.y - f.room_v - 1, 2 * f.room_u + 3, 2 * f.room_v + 3};
    // Intensify only the region the second search reads (the corridor plus the template): the
    // intensity model is then local, which a global model of scatter and beam hardening across
    // spine and lung is not.
    const RectI region = opts_.local_fit ? RectI{f.corridor.x, f.corridor.y, f.corridor.w + T.w - 1, f.corridor.h + T.h - 1}
                                               .intersect(RectI{0, 0, f.ww, f.wh})
                                         : RectI{0, 0, f.ww, f.wh};
    TumorPeak found;
    glm::dvec2 tumor_rel = predicted_tumor_px;  // where the tumour is, relative to the anatomy
    // The static reference: the tumour-free window over the region, the same on every pass.
    const BackendImage still_ref = backend_.crop_bilinear(f.window, region.x, region.y, region.w, region.h);
    const bool local = opts_.local_anatomy && (region.w < f.ww || region.h < f.wh);
    f.window_shift = s;
    if (local) s = local_anatomy_shift(f, s, region, still_ref);
    for (int pass = 0; pass < std::max(1, opts_.passes); ++pass) {
        auto t0 = Clock::now();
        s = align_anatomy(f, s, excluded, pass, local, region, still_ref);
        const bool last = pass + 1 == std::max(1, opts_.passes);
        // The breathing reference on the last pass (or every one), where the tumour's place is known best.
        const BackendImage ref = opts_.breathing_reference && (last || opts_.breathing_every_pass)
                                     ? breathing_window(f, r, s, region, excluded, tumor_rel)
                                     : still_ref;
        BackendImage intens = intensify_region(f, s, region, excluded, ref);
        r.times.intensify_s += seconds_since(t0);
        t0 = Clock::now();
        found = second_search(f, intens, region, last);
        if (opts_.breathing_choose && r.breathing_shift_px != glm::dvec2(0.0)) {
            // Two references, one answer: the one whose tumour stands out better (the corridor's
            // map only for the one kept).
            const BackendImage still = intensify_region(f, s, region, excluded, still_ref);
            TumorPeak alt = second_search(f, still, region, false);
            if (alt.peak.valid && (!found.peak.valid || alt.peak.cc > found.peak.cc)) {
                if (last) alt.map = corridor_map(f, still, region);
                found = std::move(alt);
                intens = still;
                r.breathing_shift_px = glm::dvec2(0.0);
            }
        }
        if (opts_.keep_images) r.intensified = backend_.download(intens);
        r.times.second_search_s += seconds_since(t0);
        if (!found.peak.valid) break;
        found.map_peak = glm::ivec2(found.peak.x, found.peak.y) - found.map_origin;
        found.peak.x += region.x;  // back to window pixels
        found.peak.y += region.y;
        found.peak.subpixel += glm::dvec2(region.x, region.y);
        excluded = expand(RectI{found.peak.x, found.peak.y, T.w, T.h}, opts_.box_margin_px);
        tumor_rel = glm::dvec2(f.W.x - T.x, f.W.y - T.y) + found.peak.subpixel;
    }
    if (!local) f.window_shift = s;
    return found;
}

TrackResult Tracker::track(std::size_t index, const ImageF& projection) {
    TrackResult r;
    r.index = index;
    if (index < geometry_.projections.size()) r.angle_deg = geometry_.projections[index].angle_deg;
    Frame f;
    if (index < geometry_.projections.size()) f.time_s = geometry_.projections[index].time_s;
    f.view = ViewGeometry::make(geometry_, r.angle_deg,
                                index < geometry_.projections.size() ? geometry_.projections[index].offset_mm : glm::dvec2(0.0));
    const ViewGeometry& view = f.view;
    if (projection.width != view.cols || projection.height != view.rows)
        throw InputError("projection " + std::to_string(index),
                         "is " + std::to_string(projection.width) + "x" + std::to_string(projection.height) +
                             ", the detector is " + std::to_string(view.cols) + "x" + std::to_string(view.rows));
    // NaN position until something is found: "not tracked" must not look like a position.
    r.u_px = r.v_px = std::numeric_limits<double>::quiet_NaN();
    r.status = TrackStatus::NoTumor;

    backend_.release_images();  // the previous projection's images
    auto t0 = Clock::now();
    const bool placed = place_window(f, r);
    r.times.drr_s = seconds_since(t0);
    if (!placed) return r;

    t0 = Clock::now();
    f.proj = backend_.upload(projection);  // the only image that goes up
    const NccPeak peak = first_search(f, r);
    r.times.first_search_s = seconds_since(t0);
    if (!peak.valid) {  // flat window or projection: nothing to correlate
        r.status = untrusted_status();
        miss(true);
        return r;
    }
    r.cc_first = peak.cc;
    r.second_peak_first = peak.second_cc;
    r.first = RectI{peak.x, peak.y, f.ww, f.wh};
    const bool first_weak = peak.cc < opts_.recover_below_cc || is_ambiguous(peak);

    const RectI& T = f.T;
    glm::dvec2 s = peak.subpixel - glm::dvec2(f.W.x, f.W.y);
    // A weak or ambiguous first search says little about where the anatomy is (on the clinical
    // realistic series, a breathing heart's border in the window was the best of two matches):
    // the second search then starts from the anatomy's prediction, the median of the recent
    // trusted shifts. The frame is not trusted either way.
    if (first_weak && started_) s = anatomy_.predicted_px();
    const TumorPeak found = find_tumor(f, r, s);
    r.anatomy_shift_px = s;
    const NccPeak& peak2 = found.peak;
    if (!peak2.valid) {
        r.status = untrusted_status();
        miss(first_weak);
        return r;
    }
    if (opts_.keep_images) {
        r.window_image = backend_.download(f.window);
        r.tumor_template = backend_.download(f.tumor);
    }
    r.cc_second = peak2.cc;
    const glm::dvec2 d = glm::dvec2(f.W.x, f.W.y) + s + peak2.subpixel - glm::dvec2(T.x, T.y);  // T's shift
    r.u_px = r.centroid_drr_px.x + d.x;
    r.v_px = r.centroid_drr_px.y + d.y;
    r.tumor_shift_px = d;
    r.second = RectI{r.first.x + peak2.x, r.first.y + peak2.y, T.w, T.h}.intersect(RectI{0, 0, view.cols, view.rows});
    r.second_ambiguous = found.ambiguous;
    const bool tumor_trusted = peak2.cc >= opts_.weak_second_cc && !found.ambiguous;
    const Evidence e = check(f, r, found, s);
    r.model_distance = e.model_distance;
    // Rejected, not reported: outside the allowed region, or a position the evidence is against
    // (not a tumour-like peak, far too unsure, far from the 3D model or the last trusted position).
    r.rejected = !e.inside || !tumor_trusted || !e.reportable;
    if (r.rejected) r.u_px = r.v_px = std::numeric_limits<double>::quiet_NaN();  // rejected, not followed
    const bool trusted = !first_weak && tumor_trusted && e.all() && !r.rejected;  // a trusted frame always has a position
    if (trusted)  // the very first search is full by design
        r.status = (r.full_search || reacquiring()) && started_ ? TrackStatus::Recovered : TrackStatus::Ok;
    else
        r.status = untrusted_status();
    started_ = true;
    predict(f, r, s, first_weak, e, trusted);
    return r;
}

}  // namespace lt
