// `lungtrack bench`: the paper's Table I on this machine (DRR, cross search, whole series),
// the peers side by side (plastimatch drr, OpenCV matchTemplate), and the speed/accuracy
// trade as time-vs-error plots with the Pareto front. Writes DIR/bench.csv, DIR/bench.md and
// DIR/bench_*.png; the synth inputs are cached in DIR/cache.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "app/args.h"
#include "app/bench/bench_sections.h"
#include "app/commands.h"
#include "app/format.h"
#include "app/plot/scatter.h"
#include "app/system_info.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"
#include "core/parallel.h"
#include "renderer/gl_context.h"

namespace lt {
namespace {

namespace fs = std::filesystem;
using namespace lt::bench;
using plot::ScatterPoint;
using plot::ScatterSpec;

std::string machine_description() {
    const std::string model = cpu_model();
    double load[3] = {NAN, NAN, NAN};
    std::ifstream la("/proc/loadavg");
    la >> load[0] >> load[1] >> load[2];
    return model + ", " + std::to_string(hardware_threads()) + " hardware threads, load average at start " +
           format_double("%.1f", load[0]) + " (shared machine: medians, not means)";
}

bool on_path(const std::string& prog) { return std::system(("command -v " + prog + " >/dev/null 2>&1").c_str()) == 0; }

std::string plastimatch_version() {
    FILE* p = popen("plastimatch --version 2>&1", "r");
    if (!p) return "unknown version";
    char buf[256] = {0};
    std::string s = std::fgets(buf, sizeof buf, p) ? buf : "unknown version";
    pclose(p);
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    return s;
}

// Zero error cannot sit on a log axis: drawn at a floor a decade under the smallest error,
// and labelled as exact.
void floor_zero_errors(ScatterSpec& spec) {
    double smallest = INFINITY;
    for (const ScatterPoint& p : spec.points)
        if (p.y > 0 && std::isfinite(p.y)) smallest = std::min(smallest, p.y);
    if (!std::isfinite(smallest)) return;
    for (ScatterPoint& p : spec.points)
        if (p.y == 0.0) p.y = smallest / 10.0, p.label += " (err 0)";
}

// A plot of the rows picked by `take`, with the Pareto front over (time, error(row)).
std::string plot_rows(const std::string& dir, const std::string& file, ScatterSpec spec, const BenchReport& rep,
                      const std::function<bool(const BenchRow&)>& take, const std::function<double(const BenchRow&)>& error,
                      const std::function<int(const BenchRow&)>& group, const std::function<std::string(const BenchRow&)>& label) {
    std::vector<const BenchRow*> rows;
    for (const BenchRow& r : rep.rows)
        if (take(r) && r.time.runs > 0) rows.push_back(&r);
    if (rows.empty()) return "";
    std::vector<double> t, e;
    for (const BenchRow* r : rows) t.push_back(r->time.median_s), e.push_back(error(*r));
    const auto front = pareto_front(t, e);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        ScatterPoint p;
        p.x = t[i];
        p.y = e[i];
        p.label = label(*rows[i]);
        p.group = group(*rows[i]);
        p.on_front = std::find(front.begin(), front.end(), i) != front.end();
        spec.points.push_back(p);
    }
    if (spec.log_y) floor_zero_errors(spec);
    plot::write_scatter_png((fs::path(dir) / file).string(), spec);
    return file;
}

ScatterSpec make_spec(const std::string& title, const std::string& x_label, const std::string& y_label) {
    ScatterSpec s;
    s.title = title;
    s.x_label = x_label;
    s.y_label = y_label;
    return s;
}

int engine_group(const BenchRow& r) {
    if (r.engine == "cpu") return 0;
    if (r.engine.rfind("gl", 0) == 0) return 1;
    if (r.engine == "plastimatch") return 2;
    return 3;  // opencv
}

void recommend(BenchReport& rep) {
    // DRR: the fastest front point within 1 % RMS of the exact DRR (real time), the exact DRR (accuracy).
    const BenchRow* fast_drr = nullptr;
    std::vector<const BenchRow*> drr;
    for (const BenchRow& r : rep.rows)
        if ((r.section == "drr" || r.section == "sweep-drr") && r.engine != "plastimatch" && r.time.runs) drr.push_back(&r);
    std::vector<double> t, e;
    for (auto* r : drr) t.push_back(r->time.median_s), e.push_back(r->rel_rms_pct);
    for (std::size_t i : pareto_front(t, e))
        if (drr[i]->rel_rms_pct <= 1.0 && (!fast_drr || drr[i]->time.median_s < fast_drr->time.median_s)) fast_drr = drr[i];
    if (fast_drr)
        rep.recommendations.push_back("DRR, real time: " + row_label(*fast_drr) + " (" +
                                      format_double("%.3g", fast_drr->time.median_s) + " s, RMS " +
                                      format_double("%.2g", fast_drr->rel_rms_pct) +
                                      " % of the exact DRR): the fastest point on the front within 1 % RMS");
    rep.recommendations.push_back("DRR, accuracy / QA reference: cpu: exact (Siddon/Jacobs), the reference every "
                                  "other row is measured against");
    // Tracking: the fastest sweep point within 2 points of the best success rate; the most accurate one.
    std::vector<const BenchRow*> tr;
    for (const BenchRow& r : rep.rows)
        if (r.section == "sweep-track" && r.time.runs) tr.push_back(&r);
    if (tr.empty()) return;
    double best = 0.0;
    for (auto* r : tr) best = std::max(best, std::isfinite(r->within_2mm) ? r->within_2mm : 0.0);
    const BenchRow *fast = nullptr, *acc = nullptr;
    for (auto* r : tr) {
        if (r->within_2mm >= best - 0.02 && (!fast || r->time.median_s < fast->time.median_s)) fast = r;
        if (!acc || r->within_2mm > acc->within_2mm ||
            (r->within_2mm == acc->within_2mm && r->median_mm < acc->median_mm))
            acc = r;
    }
    auto desc = [](const BenchRow* r) {
        return r->variant + " (" + format_double("%.3g", r->time.median_s) + " s/projection, " +
               format_double("%.1f", 100.0 * r->within_2mm) + " % within 2 mm, median " + format_double("%.2f", r->median_mm) + " mm, p95 " +
               format_double("%.2f", r->p95_mm) + " mm)";
    };
    if (fast) rep.recommendations.push_back("tracking, real time: " + desc(fast) +
                                            ": the fastest setting within 2 points of the best success rate");
    if (acc) rep.recommendations.push_back("tracking, accuracy: " + desc(acc) + ": the best success rate, then the lowest median error");
}

// The GL context the GL rows run on, or none (--no-gl, or no context: noted, not fatal).
std::unique_ptr<GlContext> open_gl(bool no_gl, BenchConfig& cfg, BenchReport& rep) {
    std::unique_ptr<GlContext> gl;
    if (no_gl) {
        rep.gl = "not measured (--no-gl)";
        return gl;
    }
    try {
        gl = GlContext::create_headless();
        cfg.gl = gl.get();
        const std::string renderer = gl->info().renderer;
        cfg.gl_engine = renderer.find("llvmpipe") != std::string::npos ? "gl-llvmpipe" : "gl-" + renderer.substr(0, renderer.find(' '));
        rep.gl = gl->describe();
        if (cfg.gl_engine == "gl-llvmpipe")
            rep.notes.push_back("GL rows ran on llvmpipe, Mesa's CPU rasteriser: they show the GL passes work "
                                "and what they cost on this CPU, not GPU speed (no GPU in this session)");
    } catch (const GlError& e) {
        rep.gl = std::string("none: ") + e.what();
        rep.notes.push_back("no GL rows: " + std::string(e.what()));
        // The one line that says so as it happens (bench.md's notes keep it too).
        std::fprintf(stderr, "lungtrack bench: note: no GL (%s); CPU rows only\n", printable(e.what()).c_str());
    }
    return gl;
}

// How many projections the series, the sweeps and the GL series run (--max-projections caps all).
void choose_projection_counts(const Args& a, std::size_t total, BenchConfig& cfg) {
    const std::size_t cap = a.has("max-projections") ? std::size_t(a.int_or("max-projections", 1, 1, 1 << 20)) : total;
    cfg.series_projections = std::min(total, cap);
    cfg.sweep_projections = std::min(
        cfg.series_projections, std::size_t(a.int_or("sweep-projections", cfg.quick ? 24 : 120, 1, 1 << 20)));
    cfg.gl_series_projections = std::min(cfg.series_projections, std::size_t(cfg.quick ? 12 : 60));
}

// bench_drr.png, bench_search.png, bench_track.png (those with rows), listed in rep.plots.
void write_plots(const std::string& out, const std::string& preset, const BenchConfig& cfg, BenchReport& rep) {
    const std::string gl_group = cfg.gl ? cfg.gl_engine + " (ours)" : "gl (ours)";
    ScatterSpec drr_plot = make_spec("DRR: time vs RMS error against the CPU exact DRR (" + preset + " preset)", "median time per DRR [s]",
                      "RMS error [% of the exact DRR's RMS]");
    drr_plot.group_names = {"cpu (ours)", gl_group, "plastimatch"};
    std::string f = plot_rows(
        out, "bench_drr.png", drr_plot, rep, [](const BenchRow& r) { return r.section == "drr" || r.section == "sweep-drr"; },
        [](const BenchRow& r) { return r.rel_rms_pct; }, engine_group,
        [](const BenchRow& r) { return r.variant.substr(0, r.variant.find(" (")); });
    if (!f.empty()) rep.plots.push_back(f);

    ScatterSpec search_plot = make_spec("Cross search: time vs max |CC error| against our double reference", "median time per search [s]",
                         "max |delta CC|");
    search_plot.group_names = {"cpu (ours)", gl_group, "", "opencv matchTemplate"};
    f = plot_rows(out, "bench_search.png", search_plot, rep, [](const BenchRow& r) { return r.section == "search"; },
                  [](const BenchRow& r) { return r.err_max; }, engine_group, [](const BenchRow& r) { return r.variant; });
    if (!f.empty()) rep.plots.push_back(f);

    ScatterSpec track_plot = make_spec("Tracking sweeps: time per projection vs median error (" + std::to_string(cfg.sweep_projections) +
                            " projections)",
                        "median time per projection [s]", "median error at isocentre [mm]");
    track_plot.log_y = false;
    track_plot.group_names = {"cpu (ours)"};
    f = plot_rows(out, "bench_track.png", track_plot, rep, [](const BenchRow& r) { return r.section == "sweep-track"; },
                  [](const BenchRow& r) { return r.median_mm; }, [](const BenchRow&) { return 0; },
                  [](const BenchRow& r) { return r.variant + " " + format_double("%.0f%%", 100.0 * r.within_2mm); });
    if (!f.empty()) rep.plots.push_back(f);
}

}  // namespace

int cmd_bench(const CommandArgs& argv) {
    const Args a(argv, {"out", "repeats", "max-projections", "sweep-projections", "preset", "variant"}, {"quick", "no-gl", "no-peers", "quiet", "realtime"});
    const std::string out = a.str_or("out", "bench-out");
    if (out.empty()) throw UsageError("option --out: empty folder name");
    BenchConfig cfg;
    cfg.quick = a.flag("quick");
    cfg.quiet = a.flag("quiet");
    cfg.repeats = a.int_or("repeats", cfg.quick ? 2 : 5, 1, 100);
    const std::string preset = a.str_or("preset", cfg.quick ? "small" : "clinical");
    if (preset != "small" && preset != "clinical") throw UsageError("option --preset: '" + preset + "' is not small or clinical");

    create_output_folder((fs::path(out) / "work").string());
    cfg.work_dir = (fs::path(out) / "work").string();

    BenchReport rep;
    rep.machine = machine_description();
    rep.preset = preset;
    rep.repeats = cfg.repeats;
    rep.warmup = cfg.warmup;
    const std::string variant = a.str_or("variant", "none");
    const BenchInputs in = prepare_inputs((fs::path(out) / "cache").string(), preset, variant, cfg.log);
    if (variant != "none") rep.preset += ", variant `" + variant + "`";
    if (!in.from_cache) rep.notes.push_back("inputs simulated in " + format_double("%.1f", in.synth_s) + " s (then cached)");
    choose_projection_counts(a, in.geometry.projections.size(), cfg);

    const std::unique_ptr<GlContext> gl = open_gl(a.flag("no-gl"), cfg, rep);
    cfg.plastimatch = !a.flag("no-peers") && on_path("plastimatch");
    rep.plastimatch = a.flag("no-peers") ? "not measured (--no-peers)"
                      : cfg.plastimatch ? plastimatch_version() + " (on PATH)"
                                        : "not installed: no plastimatch rows";

    bench_drr(cfg, in, rep);
    // --realtime: the real-time rows and the DRR rows their ratio is given against, in a few
    // minutes (issue #15's check), without the search and series sweeps.
    if (!a.flag("realtime")) {
        bench_search(cfg, in, rep);
        bench_series(cfg, in, rep);
    } else {
        rep.notes.push_back("--realtime: DRR and real-time rows only");
    }
    bench_realtime(cfg, in, rep);
    link_peers(rep.rows);
    recommend(rep);
    write_plots(out, preset, cfg, rep);

    write_text_atomically((fs::path(out) / "bench.csv").string(), to_csv(rep));
    write_text_atomically((fs::path(out) / "bench.md").string(), to_markdown(rep));
    std::printf("bench: %zu rows; %s/bench.md, %s/bench.csv, %zu plots\n", rep.rows.size(), out.c_str(), out.c_str(),
                rep.plots.size());
    return 0;
}

}  // namespace lt
