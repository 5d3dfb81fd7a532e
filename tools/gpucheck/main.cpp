// lungtrack-gpucheck OUTDIR [--small] [--series-budget-s S] [--projections N]
//
// A self-contained GPU check (issue #16): synthesises the thorax phantom in-process, checks
// every GL pass against the CPU reference with the tolerances of tests/gl/, times the DRR
// passes, the NCC strategies and the GPU-resident tracker, and writes OUTDIR/gpucheck.{csv,md}.
// Links no image I/O, OpenCV or GLFW, so that it runs where only a GL driver is present.
// Exit status: 0 all agreement rows pass, 1 some fail, 2 bad arguments / no GL context.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "app/bench/stats.h"
#include "core/errors.h"
#include "core/parallel.h"
#include "renderer/drr_cpu.h"
#include "renderer/gl_context.h"
#include "renderer/gl_drr.h"
#include "renderer/scene.h"
#include "sim/phantom_thorax.h"
#include "sim/rng.h"
#include "tools/gpucheck/check_report.h"
#include "tracking/gl_backend.h"
#include "tracking/gl_ncc.h"
#include "tracking/ncc.h"
#include "tracking/tracker.h"

using namespace lt;
using lt::bench::seconds_since;
using Clock = std::chrono::steady_clock;

namespace {

struct Sizes {
    std::string name;
    std::array<int, 3> ct{512, 512, 200};
    glm::dvec3 spacing_mm{0.9, 0.9, 1.6};
    int detector = 512;
    double pixel_mm = 0.8;
    int templ = 64;          // NCC template side (px)
    int constrained = 41;    // constrained search: candidates per axis
    double budget_s = 4.0;   // time per timing row (at least 3 runs)
};

Sizes make_sizes(bool small) {
    Sizes s;
    s.name = small ? "small" : "full";
    if (small) {
        s.ct = {128, 128, 50};
        s.spacing_mm = {3.6, 3.6, 6.4};
        s.detector = 128;
        s.pixel_mm = 3.2;
        s.templ = 16;
        s.constrained = 11;
        s.budget_s = 0.5;
    }
    return s;
}

gpucheck::TimingRow time_row(const std::string& what, double budget_s, const std::function<void()>& fn,
                             const std::string& note = "") {
    fn();  // warm-up: shader compilation, buffer allocation
    std::vector<double> t;
    const auto t0 = Clock::now();
    while (t.size() < 3 || (t.size() < 15 && seconds_since(t0) < budget_s)) {
        const auto a = Clock::now();
        fn();
        t.push_back(seconds_since(a));
    }
    const bench::Timing s = bench::summarize(t);
    return {what, s.runs, s.median_s, s.q1_s, s.q3_s, note};
}

double rel_rms(const ImageF& a, const ImageF& ref) {
    if (a.px.size() != ref.px.size()) return NAN;
    double d2 = 0.0, r2 = 0.0;
    for (std::size_t i = 0; i < ref.px.size(); ++i) {
        const double d = double(a.px[i]) - double(ref.px[i]);
        d2 += d * d;
        r2 += double(ref.px[i]) * double(ref.px[i]);
    }
    return std::sqrt(d2 / r2);
}

ImageF crop(const ImageF& img, const RectI& r) {
    ImageF c(r.w, r.h);
    for (int y = 0; y < r.h; ++y)
        for (int x = 0; x < r.w; ++x) c.at(x, y) = img.at(r.x + x, r.y + y);
    return c;
}

// The double-precision CPU map over `cand` (target pixels) by the direct two-pass sum.
NccMap reference_map(const ImageF& target, const ImageF& templ, const RectI& cand) {
    NccMap m;
    m.width = cand.w;
    m.height = cand.h;
    m.origin_x = cand.x;
    m.origin_y = cand.y;
    m.cc.assign(std::size_t(cand.w) * std::size_t(cand.h), 0.0);
    m.flat.assign(m.cc.size(), 0);
    parallel_for(cand.h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
        for (int x = 0; x < cand.w; ++x) {
            bool flat = false;
            const std::size_t k = std::size_t(y) * std::size_t(cand.w) + std::size_t(x);
            m.cc[k] = ncc_reference(target, templ, cand.x + x, cand.y + y, &flat);
            m.flat[k] = flat ? 1 : 0;
        }
    }, 1);
    return m;
}

struct Case {
    Scene scene;
    CbctGeometry geo;
    glm::dvec3 tumor_centroid_mm{0.0};
};

// Scanner-style angles: decreasing from 90 deg through -270 deg; 120 s for 660 projections.
Case make_case(const Sizes& s, int projections) {
    sim::PhantomParams pp;
    const glm::dvec3 iso = glm::round(sim::lobe_centre_mm(pp.tumor_lobe));
    GridGeometry grid;
    grid.size = s.ct;
    grid.spacing_mm = s.spacing_mm;
    const glm::dvec3 centre(0.0, 10.0, iso.z);
    grid.origin_mm = centre - 0.5 * glm::dvec3(grid.size[0] - 1, grid.size[1] - 1, grid.size[2] - 1) * grid.spacing_mm;
    sim::Phantom ph = sim::build_phantom(pp, grid);
    Case c;
    c.scene = make_scene(ph.ct_hu, ph.label);
    c.tumor_centroid_mm = c.scene.tumor_centroid_mm;
    c.geo.sad_mm = 1000.0;
    c.geo.sid_mm = 1536.0;
    c.geo.detector = DetectorSpec{s.detector, s.detector, s.pixel_mm, s.pixel_mm};
    c.geo.isocenter_mm = iso;
    for (int i = 0; i < projections; ++i) {
        ProjectionEntry e;
        e.angle_deg = 90.0 - 360.0 * i / projections;
        e.time_s = 120.0 * i / 660.0;
        c.geo.projections.push_back(e);
    }
    return c;
}

// Breathing motion of the tumour (mm, LPS): 10 mm SI, 3 mm AP, 4 s period.
glm::dvec3 tumor_shift_mm(double t_s) {
    const double p = std::sin(3.141592653589793 * t_s / 4.0);
    return glm::dvec3(0.0, 3.0 * p * p, 10.0 * p * p);
}

// The view with the whole geometry moved by -shift: the volume appears moved by +shift.
ViewGeometry shifted(ViewGeometry v, const glm::dvec3& shift_mm) {
    v.source_mm -= shift_mm;
    v.detector_centre_mm -= shift_mm;
    return v;
}

int run(const std::string& out_dir, bool small, double series_budget_s, int max_projections) {
    const auto t_start = Clock::now();
    const Sizes s = make_sizes(small);
    std::filesystem::create_directories(out_dir);
    gpucheck::CheckReport rep;
    rep.size = s.name;

    auto ctx = GlContext::create_headless();
    rep.gl_vendor = ctx->info().vendor;
    rep.gl_renderer = ctx->info().renderer;
    rep.gl_version = ctx->info().version;
    rep.platform = ctx->info().platform;
    std::printf("GL vendor: %s\nGL renderer: %s\nGL version: %s\nplatform: %s\n", rep.gl_vendor.c_str(),
                rep.gl_renderer.c_str(), rep.gl_version.c_str(), rep.platform.c_str());
    std::fflush(stdout);

    const int n_proj = std::max(1, max_projections);
    auto t0 = Clock::now();
    Case c = make_case(s, n_proj);
    char desc[256];
    std::snprintf(desc, sizeof desc, "thorax phantom %dx%dx%d CT at %.1fx%.1fx%.1f mm, %dx%d detector at %.1f mm (built in %.1f s)",
                  s.ct[0], s.ct[1], s.ct[2], s.spacing_mm.x, s.spacing_mm.y, s.spacing_mm.z, s.detector, s.detector,
                  s.pixel_mm, seconds_since(t0));
    rep.case_description = desc;
    std::printf("case: %s\n", desc);
    std::fflush(stdout);

    // DRR passes against the CPU exact / trilinear rule (tests/gl/gl_drr_test.cpp tolerances).
    GlVolume gvol(c.scene.full);
    GlDrr drr(*ctx);
    const double angle = 30.0;
    const ViewGeometry view = ViewGeometry::make(c.geo, angle);
    t0 = Clock::now();
    DrrOptions exact_o;
    const ImageF cpu_exact = render_drr_cpu(c.scene.full, view, exact_o);
    DrrOptions tri_o;
    tri_o.method = DrrMethod::Trilinear;
    const ImageF cpu_tri = render_drr_cpu(c.scene.full, view, tri_o);
    rep.notes.push_back("CPU reference DRRs (exact + trilinear) took " + std::to_string(seconds_since(t0)) + " s");
    const ImageF gl_exact = drr.exact(gvol, view);
    const ImageF gl_ray = drr.raymarch(gvol, view);
    const ImageF gl_slices = drr.slices(gvol, view);
    rep.agreement.push_back({"drr exact", "rel RMS vs CPU exact", rel_rms(gl_exact, cpu_exact), 1e-3});
    rep.agreement.push_back({"drr ray march", "rel RMS vs CPU trilinear", rel_rms(gl_ray, cpu_tri), 1e-3});
    rep.agreement.push_back({"drr two-directional slices", "rel RMS vs CPU exact", rel_rms(gl_slices, cpu_exact), 2e-2});

    const std::string det = std::to_string(s.detector) + "x" + std::to_string(s.detector);
    rep.timing.push_back(time_row("drr exact " + det, s.budget_s, [&] { drr.exact(gvol, view); }, "with read-back"));
    rep.timing.push_back(time_row("drr ray march " + det + " (1 voxel step)", s.budget_s, [&] { drr.raymarch(gvol, view); }, "with read-back"));
    rep.timing.push_back(time_row("drr two-directional slices " + det, s.budget_s, [&] { drr.slices(gvol, view); }, "with read-back"));
    std::printf("drr: done (%.1f s)\n", seconds_since(t_start));
    std::fflush(stdout);

    // NCC: the template is the tumour region of a noisy projection, the target the exact DRR.
    glm::dvec2 tc;
    view.project(c.tumor_centroid_mm, tc);
    const RectI tbox{int(tc.x) - s.templ / 2, int(tc.y) - s.templ / 2, s.templ, s.templ};
    ImageF noisy = gl_ray;
    sim::Rng rng(7);
    for (float& v : noisy.px) v += float(0.01 * rng.gaussian());
    const ImageF templ = crop(noisy, tbox);
    const int half = s.constrained / 2;
    const RectI constrained{tbox.x - half, tbox.y - half, s.constrained, s.constrained};
    const RectI whole{0, 0, s.detector - s.templ + 1, s.detector - s.templ + 1};
    GlNcc ncc(*ctx);
    ncc.set_target(gl_exact);
    struct Strategy {
        const char* name;
        GlNccStrategy st;
    };
    const Strategy strategies[] = {{"direct", GlNccStrategy::Direct}, {"tiled", GlNccStrategy::Tiled},
                                   {"blend", GlNccStrategy::Blend}, {"fft", GlNccStrategy::Fft}};
    for (const auto& [label, cand] : {std::pair<std::string, RectI>{"constrained " + std::to_string(s.constrained) + "^2", constrained},
                                      std::pair<std::string, RectI>{"whole image", whole}}) {
        t0 = Clock::now();
        const NccMap ref = reference_map(gl_exact, templ, cand);
        const NccPeak ref_peak = find_peak(ref, 2.0);
        rep.notes.push_back("CPU reference NCC map (" + label + ") took " + std::to_string(seconds_since(t0)) + " s");
        for (const Strategy& st : strategies) {
            NccMap map;
            const NccPeak pk = ncc.search(templ, cand, 2.0, st.st, &map);
            double worst = (map.cc.size() == ref.cc.size()) ? 0.0 : NAN;
            for (std::size_t k = 0; k < ref.cc.size() && k < map.cc.size(); ++k) {
                const double d = std::abs(map.cc[k] - ref.cc[k]);
                if (!(d <= worst)) worst = d;
            }
            const std::string pass = "ncc " + std::string(st.name) + " (" + label + " / " + std::to_string(s.templ) + "^2 template)";
            rep.agreement.push_back({pass, "max |GL - CPU double| over the map", worst, 1e-4});
            const double peak_d = (pk.valid && ref_peak.valid) ? std::sqrt(double((pk.x - ref_peak.x) * (pk.x - ref_peak.x) + (pk.y - ref_peak.y) * (pk.y - ref_peak.y))) : NAN;
            rep.agreement.push_back({pass, "peak position vs CPU (px)", peak_d, 0.0});
            const RectI where = cand;  // a structured binding cannot be captured before C++20 in clang 14
            rep.timing.push_back(time_row(pass, s.budget_s, [&] { ncc.search(templ, where, 2.0, st.st); }, "map + peak on the GPU"));
        }
    }
    rep.timing.push_back(time_row("ncc set_target (upload + serial SATs) " + det, s.budget_s, [&] { ncc.set_target(gl_exact); }));
    ncc.set_sat_build(SatBuild::ParallelScan);
    rep.timing.push_back(time_row("ncc set_target (upload + parallel-scan SATs) " + det, s.budget_s, [&] { ncc.set_target(gl_exact); }));
    ncc.set_sat_build(SatBuild::Serial);
    // Both SAT builds against double window sums of a 16-bit-offset image (60000 + small signal),
    // where float32 SATs lose the variance (tests/gl/gl_ncc_test.cpp, GlSatBuild).
    {
        ImageF offset(s.detector, s.detector);
        for (std::size_t k = 0; k < offset.px.size(); ++k) offset.px[k] = float(60000.0 + 0.5 * rng.gaussian());
        const int w = 15;
        const int cw = offset.width - w + 1;
        for (SatBuild b : {SatBuild::Serial, SatBuild::ParallelScan}) {
            const std::vector<double> sd = ncc.window_std(offset, w, w, SatPrecision::ShiftedDouble, b);
            double worst = 0.0;
            for (int y = 0; y < cw; y += 37)
                for (int x = 0; x < cw; x += 37) {
                    double m = 0.0, v = 0.0;
                    for (int t = 0; t < w; ++t)
                        for (int u = 0; u < w; ++u) m += offset.at(x + u, y + t);
                    m /= w * w;
                    for (int t = 0; t < w; ++t)
                        for (int u = 0; u < w; ++u) v += (offset.at(x + u, y + t) - m) * (offset.at(x + u, y + t) - m);
                    const double ref = std::sqrt(v / (w * w));
                    const double e = std::abs(sd[std::size_t(y) * std::size_t(cw) + std::size_t(x)] - ref) / ref;
                    if (!(e <= worst)) worst = e;
                }
            rep.agreement.push_back({std::string("sat ") + (b == SatBuild::Serial ? "serial" : "parallel scan") +
                                         " (60000 + 0.5 noise)", "window std rel err vs CPU double", worst, 1e-6});
        }
    }
    std::printf("ncc: done (%.1f s)\n", seconds_since(t_start));
    std::fflush(stdout);

    // The GPU-resident tracker on a synthesised series: projection = tumour-free DRR + the
    // tumour-only DRR of the breathing-shifted tumour + noise (made on the GPU too).
    GlVolume gfree(c.scene.tumor_free), gtum(c.scene.tumor_only);
    auto backend = make_gl_backend(c.scene, *ctx);
    Tracker tracker(*backend, c.scene, c.geo);
    std::vector<double> per_proj, err_px;
    int trusted = 0;
    const auto ts0 = Clock::now();
    std::size_t done = 0;
    for (std::size_t i = 0; i < c.geo.projections.size(); ++i) {
        if (i > 0 && seconds_since(ts0) > series_budget_s) break;
        const ViewGeometry v = ViewGeometry::make(c.geo, i);
        const glm::dvec3 sh = tumor_shift_mm(c.geo.projections[i].time_s);
        ImageF proj = drr.exact(gfree, v);
        const ImageF tum = drr.exact(gtum, shifted(v, sh));
        for (std::size_t k = 0; k < proj.px.size(); ++k) proj.px[k] += tum.px[k] + float(0.01 * rng.gaussian());
        const auto a = Clock::now();
        const TrackResult r = tracker.track(i, proj);
        per_proj.push_back(seconds_since(a));
        glm::dvec2 truth;
        if ((r.status == TrackStatus::Ok || r.status == TrackStatus::Recovered) && v.project(c.tumor_centroid_mm + sh, truth)) {
            ++trusted;
            err_px.push_back(glm::length(glm::dvec2(r.u_px, r.v_px) - truth));  // not std::hypot: GLIBC_2.35
        }
        ++done;
    }
    const bench::Timing tt = bench::summarize(per_proj);
    rep.timing.push_back({"tracker (GL backend) per projection", tt.runs, tt.median_s, tt.q1_s, tt.q3_s,
                          "660-projection series extrapolated: " + std::to_string(tt.median_s * 660.0) + " s"});
    std::sort(err_px.begin(), err_px.end());
    const double med_err = err_px.empty() ? NAN : err_px[err_px.size() / 2];
    rep.notes.push_back("tracker: " + std::to_string(done) + " of " + std::to_string(c.geo.projections.size()) +
                        " projections tracked (series budget " + std::to_string(int(series_budget_s)) + " s), " +
                        std::to_string(trusted) + " trusted, median |tracked - projected label centroid| " +
                        std::to_string(med_err) + " px (a score, not an agreement row: the centroids differ by definition)");
    std::printf("tracker: done (%.1f s)\n", seconds_since(t_start));

    rep.total_s = seconds_since(t_start);
    gpucheck::write_report(rep, out_dir);
    for (const auto& a : rep.agreement)
        std::printf("%-4s %-60s %-38s %.3g (tol %.3g)\n", a.ok() ? "ok" : "FAIL", a.pass.c_str(), a.metric.c_str(), a.value, a.tolerance);
    for (const auto& t : rep.timing) std::printf("time %-60s median %.4g s (%d runs)\n", t.what.c_str(), t.median_s, t.runs);
    std::printf("wrote %s/gpucheck.csv and gpucheck.md (%.1f s)\n", out_dir.c_str(), rep.total_s);
    return rep.all_ok() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    std::string out;
    bool small = false;
    double budget_s = 120.0;
    int projections = 660;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--small") small = true;
        else if (a == "--series-budget-s" && i + 1 < argc) budget_s = std::atof(argv[++i]);
        else if (a == "--projections" && i + 1 < argc) projections = std::atoi(argv[++i]);
        else if (!a.empty() && a[0] != '-' && out.empty()) out = a;
        else {
            std::fprintf(stderr, "lungtrack-gpucheck: unknown argument %s\n", a.c_str());
            return 2;
        }
    }
    if (out.empty() || !(budget_s > 0.0) || projections < 1) {
        std::fprintf(stderr, "usage: lungtrack-gpucheck OUTDIR [--small] [--series-budget-s S] [--projections N]\n");
        return 2;
    }
    try {
        return run(out, small, budget_s, projections);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lungtrack-gpucheck: %s\n", e.what());
        return 2;
    }
}
