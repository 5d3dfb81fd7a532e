// Whole-series rows and tracker sweeps of `lungtrack bench`, scored against the ground truth.
#include <cmath>
#include <cstdio>

#include "app/bench/bench_sections.h"
#include "app/format.h"
#include "renderer/gl_context.h"
#include "tracking/backend_factory.h"

namespace lt::bench {
namespace {

// The bench's baseline: the tracker's default options with trilinear DRRs at step 1 (track's
// "auto" picks exact for fine CTs; the "DRR exact" sweep row measures that choice).
BackendChoice track_defaults() {
    BackendChoice o;
    o.drr_method = DrrMethod::Trilinear;
    o.step_vox = 1.0;
    return o;
}

BenchRow series_row(const std::string& section, const std::string& variant, const std::string& engine,
                    const SeriesResult& s, std::size_t n) {
    BenchRow r;
    r.section = section;
    r.variant = variant;
    r.engine = engine;
    r.time = s.per_projection;
    r.time_unit = "s/projection";
    r.within_2mm = s.within_2mm;
    r.median_mm = s.median_mm;
    r.p95_mm = s.p95_mm;
    r.note = std::to_string(n) + " projections, " + format_double("%.1f", s.total_s) + " s in all, " +
             std::to_string(s.full_searches) + " full searches, p95 " + format_double("%.2f", s.p95_mm) + " mm";
    return r;
}

}  // namespace

void bench_series(const BenchConfig& cfg, const BenchInputs& in, BenchReport& rep) {
    const std::size_t n = cfg.series_projections, ns = cfg.sweep_projections;
    auto say = [&](const std::string& what, std::size_t count) {
        std::fprintf(cfg.log, "bench: series %s (%zu projections)\n", what.c_str(), count);
        std::fflush(cfg.log);
    };

    say("cpu, defaults", n);
    {
        const auto b = make_backend(in.scene, track_defaults());
        BenchRow r = series_row("series", "two-stage tracker, defaults", "cpu", run_series(*b, in, {}, n, cfg.quiet ? nullptr : cfg.log), n);
        r.peer = "cpu+opencv: two-stage tracker, defaults";
        r.note += "; window scale " + format_double("%g", TrackerOptions{}.window_scale) + ", radius " +
                  std::to_string(TrackerOptions{}.search_radius_px) + " px, trilinear DRR step 1";
        rep.rows.push_back(r);
    }
    say("cpu with OpenCV NCC", n);
    {
        BackendChoice o = track_defaults();
        o.cpu_ncc = NccMethod::OpenCv;
        const auto b = make_backend(in.scene, o);
        BenchRow r = series_row("series", "two-stage tracker, defaults", "cpu+opencv", run_series(*b, in, {}, n, cfg.quiet ? nullptr : cfg.log), n);
        r.note += "; every search by cv::matchTemplate";
        rep.rows.push_back(r);
    }
    if (cfg.gl) {
        const std::size_t ng = cfg.gl_series_projections;
        cfg.gl->make_current();
        for (const auto& [name, method] : {std::pair{"exact DRR", DrrMethod::Exact},
                                            std::pair{"two-directional DRR", DrrMethod::Slices}}) {
            say(std::string("gl, ") + name, ng);
            BackendChoice o;
            o.kind = BackendKind::Gl;
            o.drr_method = method;
            auto b = make_backend(in.scene, o, cfg.gl);
            BenchRow r = series_row("series", std::string("two-stage tracker, ") + name, cfg.gl_engine,
                                    run_series(*b, in, {}, ng, cfg.quiet ? nullptr : cfg.log), ng);
            rep.rows.push_back(r);
        }
    }

    // Sweeps: one knob at a time around the defaults, on the first `ns` projections.
    auto sweep = [&](const std::string& variant, const std::string& knob, double value, const TrackerOptions& topt,
                     const BackendChoice& bopt) {
        say("sweep " + variant, ns);
        const auto b = make_backend(in.scene, bopt);
        BenchRow r = series_row("sweep-track", variant, "cpu", run_series(*b, in, topt, ns, cfg.quiet ? nullptr : cfg.log), ns);
        r.knob_name = knob;
        r.knob = value;
        rep.rows.push_back(r);
    };
    const TrackerOptions def;
    for (int radius : cfg.quick ? std::vector<int>{4, 20} : std::vector<int>{4, 10, 20, 40}) {
        TrackerOptions t = def;
        t.search_radius_px = radius;
        sweep("search radius " + std::to_string(radius) + " px" + (radius == def.search_radius_px ? " (default)" : ""),
              "search_radius_px", radius, t, track_defaults());
    }
    for (double scale : cfg.quick ? std::vector<double>{2.0, 4.0} : std::vector<double>{2.0, 2.5, 3.0, 3.5, 4.0}) {
        if (scale == def.window_scale) continue;  // the default is the radius row marked "(default)"
        TrackerOptions t = def;
        t.window_scale = scale;
        sweep("window scale " + format_double("%g", scale), "window_scale", scale, t, track_defaults());
    }
    for (const auto& [name, method, step] : {std::tuple{"DRR exact", DrrMethod::Exact, 1.0},
                                             std::tuple{"DRR trilinear step 2", DrrMethod::Trilinear, 2.0},
                                             std::tuple{"DRR trilinear step 0.5", DrrMethod::Trilinear, 0.5}}) {
        if (cfg.quick && step == 0.5) continue;
        BackendChoice o = track_defaults();
        o.drr_method = method;
        o.step_vox = step;
        sweep(name, "step_vox", step, def, o);
    }
    rep.notes.push_back("pyramid level: the tracker exposes no image pyramid (its second search is coarse-to-fine "
                        "internally, not a user knob), so there is no pyramid sweep");
    rep.notes.push_back("detector binning for tracking: the tracker renders its DRRs at full detector resolution over "
                        "ROIs (binning is used only to score window placements, placement_binning = " +
                        std::to_string(def.placement_binning) +
                        "); the binning trade is measured on DRRs (sweep-drr)");
}

}  // namespace lt::bench
