// `lungtrack track`: the two-stage NCC tracker over a CBCT series (DESIGN.md command line).
// Writes DIR/track.csv and DIR/summary.json (atomically), and with --report the PNGs of the
// misses and the trajectory plot into DIR/report/. Ground truth only scores.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/args.h"
#include "app/commands.h"
#include "app/report.h"
#include "app/track_csv.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "renderer/scene.h"
#include "tracking/cpu_backend.h"
#include "tracking/gl_backend.h"
#include "tracking/metrics.h"
#include "tracking/tracker.h"

namespace lt {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kMissThresholdMm = 2.0;  // the success criterion: within 2 mm at the isocentre
constexpr std::size_t kMaxMissImages = 200;

class ProgressBar {
public:
    explicit ProgressBar(bool quiet) : tty_(!quiet && isatty(fileno(stderr)) != 0), t0_(Clock::now()) {}
    void update(std::size_t done, std::size_t total, std::size_t weak) {
        if (!tty_) return;
        const int width = 40, fill = int(double(width) * double(done) / double(total));
        std::fprintf(stderr, "\rtracking [%s%s] %zu/%zu  weak %zu  %.1f s", std::string(fill, '#').c_str(),
                     std::string(width - fill, ' ').c_str(), done, total, weak, seconds_since(t0_));
        if (done == total) std::fputc('\n', stderr);
        std::fflush(stderr);
    }

private:
    bool tty_;
    Clock::time_point t0_;
};

std::string fmt(double v, int digits = 4) { return csv_number(v, digits); }

// JSON has no inf/NaN: write null.
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

int cmd_track(const CommandArgs& argv) {
    const Args a(argv,
                 {"ct", "series", "tumor", "structure", "geometry", "out", "groundtruth", "backend", "window-scale", "search-radius-px",
                  "intensification", "drr-method", "step-vox", "ncc", "max-projections", "recover-below-cc",
                  "motion-margin-mm"},
                 {"report", "quiet"});
    const std::string ct_path = a.str("ct"), tumor_path = a.str("tumor"), geometry_path = a.str("geometry");
    const std::string out = a.str("out");
    if (out.empty()) throw UsageError("option --out: empty folder name");
    const std::string backend_name = a.str_or("backend", "cpu");
    if (backend_name != "cpu" && backend_name != "gl") throw UsageError("option --backend: '" + backend_name + "' is not cpu or gl");

    TrackerOptions topt;
    topt.window_scale = a.number_or("window-scale", topt.window_scale, 1.2, 6.0);
    topt.search_radius_px = a.int_or("search-radius-px", topt.search_radius_px, 0, 256);
    topt.recover_below_cc = a.number_or("recover-below-cc", topt.recover_below_cc, -1.0, 1.0);
    topt.motion_margin_mm = a.number_or("motion-margin-mm", topt.motion_margin_mm, 0.0, 100.0);
    if (a.has("intensification")) topt.intensification = parse_intensification(a.str("intensification"));
    CpuBackendOptions bopt;
    // "auto": default_tracking_drr_method (tracking/tracker.h), as the view's tracker.
    std::string method = a.str_or("drr-method", "auto");
    if (method != "auto" && method != "exact" && method != "trilinear" && !(method == "slices" && backend_name == "gl"))
        throw UsageError("option --drr-method: '" + method + "' is not auto, exact or trilinear" +
                         (backend_name == "gl" ? " or slices" : " (slices needs --backend gl)"));
    bopt.drr.step_vox = a.number_or("step-vox", 1.0, 0.05, 4.0);
    // NCC: ours (SAT + direct/Fourier numerator) or OpenCV on the CPU; direct or tiled on GL.
    const std::string ncc = a.str_or("ncc", backend_name == "gl" ? "direct" : "ours");
    GlBackendOptions gopt;
    gopt.step_vox = bopt.drr.step_vox;
    if (backend_name == "cpu" && ncc == "ours")
        bopt.ncc = NccMethod::Auto;
    else if (backend_name == "cpu" && ncc == "opencv")
        bopt.ncc = NccMethod::OpenCv;
    else if (backend_name == "gl" && ncc == "direct")
        gopt.ncc = GlNccStrategy::Direct;
    else if (backend_name == "gl" && ncc == "tiled")
        gopt.ncc = GlNccStrategy::Tiled;
    else
        throw UsageError("option --ncc: '" + ncc + "' is not " +
                         (backend_name == "gl" ? "direct or tiled (GL)" : "ours or opencv (CPU)"));
    const bool report = a.flag("report"), quiet = a.flag("quiet");

    // Inputs: everything is read and checked before anything is written.
    const auto t_setup = Clock::now();
    const CbctGeometry geometry = read_geometry_input(geometry_path);
    CaseInfo case_info;
    const VolumeF ct = read_ct_input(ct_path, a.str_or("series", ""), &case_info);
    const VolumeU8 label = read_tumor_input(tumor_path, a.str_or("structure", ""), ct, case_info);
    std::vector<TruthPoint> truth;
    if (a.has("groundtruth")) truth = match_truth(a.str("groundtruth"), read_groundtruth_csv(a.str("groundtruth")), geometry);
    std::size_t n = geometry.projections.size();
    if (a.has("max-projections")) n = std::min(n, std::size_t(a.int_or("max-projections", int(n), 1, 1 << 20)));
    if (method == "auto") method = default_tracking_drr_method(ct.grid) == DrrMethod::Exact ? "exact" : "trilinear";
    bopt.drr.method = method == "exact" ? DrrMethod::Exact : DrrMethod::Trilinear;
    gopt.drr_method = method == "exact" ? GlDrrMethod::Exact : method == "slices" ? GlDrrMethod::Slices : GlDrrMethod::Raymarch;
    const Scene scene = make_scene(ct, label);
    const double setup_s = seconds_since(t_setup);

    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec || !fs::is_directory(out)) throw UsageError("cannot create output folder '" + out + "': " + ec.message());

    // One tracker, two compute backends: the CPU one is the reference the GL one is tested against.
    std::unique_ptr<ComputeBackend> backend_ptr;
    if (backend_name == "gl")
        backend_ptr = make_gl_backend(scene, gopt);
    else
        backend_ptr = std::make_unique<CpuBackend>(scene, bopt);
    ComputeBackend& backend = *backend_ptr;
    Tracker tracker(backend, scene, geometry, topt);
    std::vector<TrackResult> results;
    results.reserve(n);
    ProgressBar bar(quiet);
    double load_s = 0.0;
    StageTimes sum;
    std::map<std::string, int> status_counts;
    std::size_t weak = 0, full_searches = 0;
    const auto t_track = Clock::now();
    for (std::size_t i = 0; i < n; ++i) {
        const auto t0 = Clock::now();
        const ImageF proj = load_projection(geometry, i);
        load_s += seconds_since(t0);
        TrackResult r = tracker.track(i, proj);
        sum.drr_s += r.times.drr_s;
        sum.first_search_s += r.times.first_search_s;
        sum.intensify_s += r.times.intensify_s;
        sum.second_search_s += r.times.second_search_s;
        ++status_counts[r.status];
        weak += r.status == "weak" || r.status == "no_tumor";
        full_searches += r.full_search;
        results.push_back(std::move(r));
        bar.update(i + 1, n, weak);
    }
    const double track_s = seconds_since(t_track);

    // track.csv
    const std::string csv = track_csv(results, truth, geometry);

    // summary.json
    nlohmann::json s;
    s["format"] = "lungtrack-track-summary";
    s["version"] = 1;
    s["backend"] = backend.name();
    s["projections"] = n;
    s["status_counts"] = status_counts;
    s["full_searches"] = full_searches;
    s["options"] = {{"window_scale", topt.window_scale},
                    {"search_radius_px", topt.search_radius_px},
                    {"intensification", to_string(topt.intensification)},
                    {"recover_below_cc", topt.recover_below_cc},
                    {"motion_margin_mm", topt.motion_margin_mm},
                    {"drr_method", method},
                    {"step_vox", bopt.drr.step_vox},
                    {"ncc", ncc}};
    s["timings_s"] = {{"setup", setup_s},          {"load_projections", load_s},
                      {"drr", sum.drr_s},          {"first_search", sum.first_search_s},
                      {"intensify", sum.intensify_s}, {"second_search", sum.second_search_s},
                      {"tracking", track_s},       {"total", setup_s + track_s}};
    std::vector<std::size_t> report_rows;  // what gets a PNG: misses (with truth) or weak results
    if (!truth.empty()) {
        std::vector<double> errors;
        nlohmann::json misses = nlohmann::json::array();
        for (const TrackResult& r : results) {
            const TruthPoint& t = truth[r.index];
            const double e = error_at_iso_mm(geometry, r.u_px, r.v_px, t.u_px, t.v_px);
            errors.push_back(e);
            if (!(e <= kMissThresholdMm)) {
                misses.push_back({{"index", r.index}, {"angle_deg", r.angle_deg}, {"error_mm", num(e)}, {"status", r.status}});
                report_rows.push_back(r.index);
            }
        }
        const ErrorSummary es = summarize_errors(errors);
        s["groundtruth"] = {{"file", a.str("groundtruth")},
                            {"scored", es.scored},
                            {"within_1mm", es.within_1mm},
                            {"within_2mm", es.within_2mm},
                            {"within_3mm", es.within_3mm},
                            {"median_mm", num(es.median_mm)},
                            {"p95_mm", num(es.p95_mm)},
                            {"max_mm", num(es.max_mm)},
                            {"miss_threshold_mm", kMissThresholdMm},
                            {"misses", misses}};
    } else {
        for (const TrackResult& r : results)
            if (r.status == "weak" || r.status == "no_tumor") report_rows.push_back(r.index);
    }

    if (report) {
        const fs::path dir = fs::path(out) / "report";
        fs::create_directories(dir, ec);
        if (ec) throw UsageError("cannot create report folder '" + dir.string() + "': " + ec.message());
        std::size_t written = 0;
        for (std::size_t idx : report_rows) {
            if (written == kMaxMissImages) break;
            const TrackResult& r = results[idx];
            char name[64], caption[160];
            std::snprintf(name, sizeof name, "miss_%04zu.png", idx);
            const TruthPoint t = truth.empty() ? TruthPoint{} : truth[idx];
            const double e = t.known ? error_at_iso_mm(geometry, r.u_px, r.v_px, t.u_px, t.v_px) : NAN;
            std::snprintf(caption, sizeof caption, "#%zu  %.2f deg  %s  cc1 %.3f cc2 %.3f  err %s mm", idx, r.angle_deg,
                          r.status.c_str(), r.cc_first, r.cc_second, std::isfinite(e) ? fmt(e, 2).c_str() : "-");
            write_projection_report_png((dir / name).string(), load_projection(geometry, idx), r, t, caption);
            ++written;
        }
        write_trajectory_png((dir / "trajectory.png").string(), results, truth);
        s["report"] = {{"folder", dir.string()}, {"projection_images", written},
                       {"images_left_out", report_rows.size() - written}};
    }

    write_text_atomically((fs::path(out) / "track.csv").string(), csv);
    write_text_atomically((fs::path(out) / "summary.json").string(), s.dump(2) + "\n");

    std::printf("track: %zu projections in %.1f s (setup %.1f s; drr %.1f, first %.1f, intensify %.1f, second %.1f, load %.1f)\n",
                n, setup_s + track_s, setup_s, sum.drr_s, sum.first_search_s, sum.intensify_s, sum.second_search_s, load_s);
    for (const auto& [k, v] : status_counts) std::printf("  %s: %d\n", k.c_str(), v);
    if (s.contains("groundtruth")) {
        const auto& gt = s["groundtruth"];
        std::printf("  within 1/2/3 mm: %.1f%% / %.1f%% / %.1f%%, median %.2f mm, p95 %.2f mm, misses %zu\n",
                    100.0 * gt["within_1mm"].get<double>(), 100.0 * gt["within_2mm"].get<double>(),
                    100.0 * gt["within_3mm"].get<double>(), gt["median_mm"].is_number() ? gt["median_mm"].get<double>() : NAN,
                    gt["p95_mm"].is_number() ? gt["p95_mm"].get<double>() : NAN,
                    gt["misses"].size());
    }
    std::printf("  results: %s/track.csv, %s/summary.json\n", out.c_str(), out.c_str());
    return 0;
}

}  // namespace lt
