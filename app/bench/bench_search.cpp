// Cross-search rows of `lungtrack bench` (paper, Table I: NCC unconstrained / constrained / GPU).
#include <chrono>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "app/bench/bench_sections.h"
#include "app/format.h"
#include "io/projection_io.h"
#include "renderer/gl_context.h"
#include "tracking/backend_factory.h"
#include "tracking/gl_ncc.h"
#include "tracking/ncc.h"

namespace lt::bench {
namespace {

// Differences of a map (origin ox, oy in target pixels; w x h; row-major) against the reference.
struct MapError {
    double rms = 0.0, max_abs = 0.0;
};
MapError map_error(const NccMap& ref, int ox, int oy, int w, int h, const std::function<double(int, int)>& at) {
    MapError e;
    double d2 = 0.0;
    long n = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int rx = ox + x - ref.origin_x, ry = oy + y - ref.origin_y;
            if (rx < 0 || ry < 0 || rx >= ref.width || ry >= ref.height) continue;
            const double d = at(x, y) - ref.at(rx, ry);
            d2 += d * d;
            e.max_abs = std::max(e.max_abs, std::isfinite(d) ? std::abs(d) : INFINITY);
            ++n;
        }
    e.rms = n ? std::sqrt(d2 / double(n)) : NAN;
    return e;
}

BenchRow search_row(const std::string& variant, const std::string& engine, const Timing& t, const MapError& e,
                    double peak_dx, double peak_dy) {
    BenchRow r;
    r.section = "search";
    r.variant = variant;
    r.engine = engine;
    r.time = t;
    r.err_rms = e.rms;
    r.err_max = e.max_abs;
    r.peak_offset_px = std::hypot(peak_dx, peak_dy);
    return r;
}

// The problem every search row solves: the tracker's matching window over one projection.
struct SearchProblem {
    ImageF target, templ;
    RectI constrained;
    double excl = 0.0;  // peak exclusion radius
};

// One candidate set with its reference (our direct double-precision map) and peak.
struct SearchCase {
    const char* name;
    RectI cand;  // empty: the whole image
    const NccMap* ref;
    NccPeak peak;
    int positions;
};

MapError error_of(const NccMap& ref, const NccMap& map) {
    return map_error(ref, map.origin_x, map.origin_y, map.width, map.height, [&](int x, int y) { return map.at(x, y); });
}

// Ours on the CPU: the automatic choice (Fourier numerator for the whole image) and direct; the
// whole-image direct row is the reference's own (single) run.
void cpu_rows(const BenchConfig& cfg, const SearchProblem& pb, const SearchCase& c, const Timing& t_ref_full,
              BenchReport& rep) {
    const bool full = c.cand.empty();
    for (NccMethod m : {NccMethod::Auto, NccMethod::Direct}) {
        NccMap map;
        const bool is_ref = full && m == NccMethod::Direct;
        const Timing t = is_ref ? t_ref_full
                                : time_runs(cfg.warmup, cfg.repeats, [&] { map = ncc_map(pb.target, pb.templ, c.cand, m); });
        if (is_ref) map = *c.ref;
        const NccPeak p = find_peak(map, pb.excl);
        BenchRow r = search_row(std::string(c.name) + (m == NccMethod::Auto ? ", auto" : ", direct"), "cpu", t,
                                error_of(*c.ref, map), p.x - c.peak.x, p.y - c.peak.y);
        r.peer = std::string("opencv: ") + c.name;
        r.note = std::to_string(c.positions) + " positions";
        if (is_ref) r.note += "; this is the reference (one run, no warm-up)";
        rep.rows.push_back(r);
    }
}

// OpenCV matchTemplate on the raw float data: the whole target, or the crop the constrained
// candidates need.
void opencv_row(const BenchConfig& cfg, const SearchProblem& pb, const SearchCase& c, BenchReport& rep) {
    const ImageF& target = pb.target;
    const ImageF& templ = pb.templ;
    const RectI crop = c.cand.empty() ? RectI{0, 0, target.width, target.height}
                                      : RectI{c.ref->origin_x, c.ref->origin_y, c.ref->width + templ.width - 1,
                                              c.ref->height + templ.height - 1};
    const cv::Mat T(target.height, target.width, CV_32F, const_cast<float*>(target.px.data()));
    const cv::Mat W(templ.height, templ.width, CV_32F, const_cast<float*>(templ.px.data()));
    cv::Mat res;
    const Timing t = time_runs(cfg.warmup, cfg.repeats, [&] {
        cv::matchTemplate(T(cv::Rect(crop.x, crop.y, crop.w, crop.h)), W, res, cv::TM_CCOEFF_NORMED);
    });
    cv::Point best;
    cv::minMaxLoc(res, nullptr, nullptr, nullptr, &best);
    BenchRow r = search_row(c.name, "opencv", t,
                            map_error(*c.ref, crop.x, crop.y, res.cols, res.rows,
                                      [&](int x, int y) { return double(res.at<float>(y, x)); }),
                            crop.x + best.x - c.peak.x, crop.y + best.y - c.peak.y);
    r.note = "cv::matchTemplate TM_CCOEFF_NORMED, float";
    rep.rows.push_back(r);
}

// Ours on the GPU, per strategy (target upload and SATs once, timed apart).
void gl_rows(const BenchConfig& cfg, const SearchProblem& pb, const SearchCase& c, BenchReport& rep) {
    cfg.gl->make_current();
    GlNcc ncc(*cfg.gl);
    const auto t0 = std::chrono::steady_clock::now();
    ncc.set_target(pb.target);
    const double upload_s = seconds_since(t0);
    for (GlNccStrategy s : {GlNccStrategy::Direct, GlNccStrategy::Tiled, GlNccStrategy::Blend, GlNccStrategy::Fft}) {
        NccMap map;
        // Whole image on a CPU rasteriser takes long: one run (its map download included),
        // the shaders already warm from the constrained case.
        const bool single = c.cand.empty() && !cfg.quick;
        NccPeak p;
        Timing t;
        if (single) {
            const auto t1 = std::chrono::steady_clock::now();
            p = ncc.search(pb.templ, c.cand, pb.excl, s, &map);
            t = summarize({seconds_since(t1)});
        } else {
            t = time_runs(cfg.warmup, cfg.repeats, [&] { p = ncc.search(pb.templ, c.cand, pb.excl, s, nullptr); });
            ncc.search(pb.templ, c.cand, pb.excl, s, &map);  // the map for the accuracy, untimed
        }
        BenchRow r = search_row(std::string(c.name) + ", " + to_string(s), cfg.gl_engine, t, error_of(*c.ref, map),
                                p.x - c.peak.x, p.y - c.peak.y);
        r.peer = std::string("cpu: ") + c.name + ", auto";
        r.note = "target upload + SATs " + format_double("%.1f ms", upload_s * 1e3) + ", once per projection" +
                 (single ? "; one run, map download included" : "");
        rep.rows.push_back(r);
    }
    cfg.gl->check("bench GL search");
}

}  // namespace

void bench_search(const BenchConfig& cfg, const BenchInputs& in, BenchReport& rep) {
    // The real problem: the tracker's matching window of projection 0 and that projection.
    SearchProblem pb;
    pb.target = load_projection(in.geometry, 0);
    const auto probe_backend = make_backend(in.scene, BackendChoice{});
    TrackerOptions topt;
    topt.keep_images = true;
    Tracker probe(*probe_backend, in.scene, in.geometry, topt);
    const TrackResult tr = probe.track(0, pb.target);
    pb.templ = tr.window_image;
    if (pb.templ.empty()) {
        rep.notes.push_back("search rows skipped: the tracker found no matching window on projection 0");
        return;
    }
    const ImageF& target = pb.target;
    const ImageF& templ = pb.templ;
    const int R = topt.search_radius_px;
    pb.constrained = RectI{tr.first.x - R, tr.first.y - R, 2 * R + 1, 2 * R + 1};
    pb.excl = 0.5 * std::min(templ.width, templ.height);
    std::fprintf(cfg.log, "bench: search rows (%dx%d window over %dx%d projection, constrained +-%d px)\n", templ.width,
                 templ.height, target.width, target.height, R);
    std::fflush(cfg.log);

    // References: our direct double-precision sums. The whole-image one is also its timed row
    // (one run: on the clinical preset it is billions of multiply-adds).
    const auto t_ref = std::chrono::steady_clock::now();
    const NccMap ref_full = ncc_map(target, templ, {}, NccMethod::Direct);
    const Timing t_ref_full = summarize({seconds_since(t_ref)});
    const NccMap ref_con = ncc_map(target, templ, pb.constrained, NccMethod::Direct);
    const int positions_full = ref_full.width * ref_full.height, positions_con = ref_con.width * ref_con.height;
    const double px_full = double(positions_full) * templ.width * templ.height;

    // Constrained first: its runs also warm the GL shaders up for the long whole-image ones.
    const SearchCase cases[] = {{"constrained", pb.constrained, &ref_con, find_peak(ref_con, pb.excl), positions_con},
                                {"whole image", RectI{}, &ref_full, find_peak(ref_full, pb.excl), positions_full}};
    for (const SearchCase& c : cases) {
        cpu_rows(cfg, pb, c, t_ref_full, rep);
        opencv_row(cfg, pb, c, rep);
        if (cfg.gl) gl_rows(cfg, pb, c, rep);
    }
    rep.notes.push_back("search problem: the tracker's " + std::to_string(templ.width) + "x" +
                        std::to_string(templ.height) + " matching window of projection 0 over the " +
                        std::to_string(target.width) + "x" + std::to_string(target.height) +
                        " projection; whole image = " + std::to_string(positions_full) + " positions (" +
                        format_double("%.3g", px_full) + " multiply-adds for a direct numerator), constrained = +-" +
                        std::to_string(R) + " px (" + std::to_string(positions_con) + " positions)");
}

}  // namespace lt::bench
