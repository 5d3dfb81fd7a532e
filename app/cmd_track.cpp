// `lungtrack track`: the two-stage NCC tracker over a CBCT series (DESIGN.md command line).
// Writes DIR/track.csv and DIR/summary.json (atomically; the summary remembers the inputs and
// settings), and with --report the QA report (app/qa_report.h) into DIR/report/. Ground truth
// only scores.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/args.h"
#include "app/backend_args.h"
#include "app/geometry_args.h"
#include "app/commands.h"
#include "app/progress.h"
#include "app/qa_report.h"
#include "app/results_inputs.h"
#include "app/setup_pose_step.h"
#include "app/track_csv.h"
#include "app/track_motion3d.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "renderer/scene.h"
#include "tracking/backend_factory.h"
#include "tracking/metrics.h"
#include "tracking/tracker.h"

namespace lt {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kMissThresholdMm = 2.0;  // the success criterion: within 2 mm at the isocentre
constexpr int kMaxMissImages = 200;  // per-miss images and automatic-miss tiles in the report

// JSON has no inf/NaN: write null.
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Where the tracker did not vouch for its position: runs of consecutive weak / lost frames,
// [{"from": first index, "to": last index, "lost": how many of them lost}].
nlohmann::json untrusted_runs(const std::vector<TrackResult>& results) {
    nlohmann::json runs = nlohmann::json::array();
    for (std::size_t i = 0; i < results.size();) {
        auto untrusted = [&](std::size_t k) {
            return results[k].status == TrackStatus::Weak || results[k].status == TrackStatus::Lost;
        };
        if (!untrusted(i)) {
            ++i;
            continue;
        }
        std::size_t j = i, lost = 0;
        for (; j < results.size() && untrusted(j); ++j) lost += results[j].status == TrackStatus::Lost;
        runs.push_back({{"from", results[i].index}, {"to", results[j - 1].index}, {"lost", lost}});
        i = j;
    }
    return runs;
}

}  // namespace

int cmd_track(const CommandArgs& argv) {
    const Args a(argv,
                 {"ct", "series", "tumor", "structure", "geometry", "isocenter-mm", "out", "groundtruth", "backend", "window-scale", "search-radius-px",
                  "intensification", "drr-method", "step-vox", "ncc", "max-projections", "recover-below-cc",
                  "motion-margin-mm", "register-pose"},
                 {"report", "quiet"});
    const std::string ct_path = a.str("ct"), tumor_path = a.str("tumor"), geometry_path = a.str("geometry");
    const std::string out = a.str("out");
    if (out.empty()) throw UsageError("option --out: empty folder name");
    BackendChoice choice;
    choice.kind = parse_backend(a, BackendKind::Cpu);

    TrackerOptions topt;
    topt.window_scale = a.number_or("window-scale", topt.window_scale, 1.2, 6.0);
    topt.search_radius_px = a.int_or("search-radius-px", topt.search_radius_px, 0, 256);
    topt.recover_below_cc = a.number_or("recover-below-cc", topt.recover_below_cc, -1.0, 1.0);
    topt.motion_margin_mm = a.number_or("motion-margin-mm", topt.motion_margin_mm, 0.0, 100.0);
    if (a.has("intensification")) topt.intensification = parse_intensification(a.str("intensification"));
    // "auto" (nullopt): default_tracking_drr_method (tracking/tracker.h), as the view's tracker.
    const std::optional<DrrMethod> method = parse_drr_method(a, "drr-method", "auto", choice.kind, true);
    choice.step_vox = a.number_or("step-vox", 1.0, 0.05, 4.0);
    parse_ncc(a, choice);
    const bool report = a.flag("report"), quiet = a.flag("quiet");

    // Inputs: everything is read and checked before anything is written.
    const auto t_setup = Clock::now();
    const CbctGeometry geometry = read_geometry_arg(a, geometry_path);
    CaseInfo case_info;
    VolumeF ct = read_ct_input(ct_path, a.str_or("series", ""), &case_info);
    VolumeU8 label = read_tumor_input(tumor_path, a.str_or("structure", ""), ct, case_info);
    std::vector<TruthPoint> truth;
    if (a.has("groundtruth")) truth = match_truth(a.str("groundtruth"), read_groundtruth_csv(a.str("groundtruth")), geometry);
    std::size_t n = geometry.projections.size();
    if (a.has("max-projections")) n = std::min(n, std::size_t(a.int_or("max-projections", int(n), 1, 1 << 20)));
    choice.drr_method = method ? *method : default_tracking_drr_method(ct.grid);
    const nlohmann::json setup_pose = register_and_apply_setup_pose(a, geometry, n, ct, label);  // before the scene
    const Scene scene = make_scene(ct, label);
    const double setup_s = seconds_since(t_setup);

    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec || !fs::is_directory(out)) throw UsageError("cannot create output folder '" + out + "': " + ec.message());

    // One tracker, two compute backends: the CPU one is the reference the GL one is tested against.
    const std::unique_ptr<ComputeBackend> backend_ptr = make_backend(scene, choice);
    ComputeBackend& backend = *backend_ptr;
    Tracker tracker(backend, scene, geometry, topt);
    std::vector<TrackResult> results;
    results.reserve(n);
    Progress bar("track", n, quiet);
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
        ++status_counts[track_status_name(r.status)];
        weak += r.status == TrackStatus::Weak || r.status == TrackStatus::Lost || r.status == TrackStatus::NoTumor;
        full_searches += r.full_search;
        results.push_back(std::move(r));
        bar.update(i + 1, "weak " + std::to_string(weak));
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
    s["untrusted_runs"] = untrusted_runs(results);
    s["full_searches"] = full_searches;
    s["setup_pose"] = setup_pose;
    s["options"] = {{"window_scale", topt.window_scale},
                    {"search_radius_px", topt.search_radius_px},
                    {"intensification", to_string(topt.intensification)},
                    {"recover_below_cc", topt.recover_below_cc},
                    {"motion_margin_mm", topt.motion_margin_mm},
                    {"drr_method", to_string(choice.drr_method)},
                    {"step_vox", choice.step_vox},
                    {"ncc", ncc_name(choice)}};
    s["timings_s"] = {{"setup", setup_s},          {"load_projections", load_s},
                      {"drr", sum.drr_s},          {"first_search", sum.first_search_s},
                      {"intensify", sum.intensify_s}, {"second_search", sum.second_search_s},
                      {"tracking", track_s},       {"total", setup_s + track_s}};
    // What the results remember, so `report`/`view --results DIR` need nothing else (app/results_inputs.h).
    s["software"] = {{"name", "lungtrack"}, {"version", LT_VERSION}};
    s["command"] = command_line("track", argv);
    s["case"] = {{"patient_id", case_info.patient_id}, {"series_description", case_info.series_description}};
    s["device"] = choice.kind == BackendKind::Gl ? backend.name() : cpu_description();
    s["inputs"] = describe_inputs({{"ct", ct_path}, {"tumor", tumor_path}, {"geometry", geometry_path},
                                   {"groundtruth", a.str_or("groundtruth", "")}});
    s["settings"] = tracker_settings(topt);
    s["settings"].update(s["options"]);
    s["settings"]["backend"] = choice.kind == BackendKind::Gl ? "gl" : "cpu";
    if (a.has("series")) s["settings"]["series"] = a.str("series");
    if (a.has("isocenter-mm")) s["settings"]["isocenter_mm"] = {geometry.isocenter_mm.x, geometry.isocenter_mm.y, geometry.isocenter_mm.z};
    if (a.has("structure")) s["settings"]["structure"] = a.str("structure");
    if (!truth.empty()) {
        std::vector<double> errors;
        nlohmann::json misses = nlohmann::json::array();
        for (const TrackResult& r : results) {
            const TruthPoint& t = truth[r.index];
            const double e = error_at_iso_mm(geometry, r.u_px, r.v_px, t.u_px, t.v_px);
            errors.push_back(e);
            if (!(e <= kMissThresholdMm)) {
                misses.push_back({{"index", r.index}, {"angle_deg", r.angle_deg}, {"error_mm", num(e)}, {"status", track_status_name(r.status)}});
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
    }

    // The tumour's 3D motion from the trusted 2D positions (issue #13).
    const Motion3dOutputs m3 = motion3d_outputs(geometry, results, scene.tumor_centroid_mm, a.str_or("groundtruth", ""));
    s["motion3d"] = m3.block;
    if (!m3.scores.is_null()) s["motion3d_groundtruth"] = m3.scores;

    write_text_atomically((fs::path(out) / "trajectory3d.csv").string(), m3.csv);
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
    std::printf("%s\n", motion3d_console_line(m3).c_str());
    std::printf("  results: %s/track.csv, %s/summary.json, %s/trajectory3d.csv\n", out.c_str(), out.c_str(), out.c_str());
    if (report) {  // the QA report of these results, as `lungtrack report` makes it
        QaReportRequest q;
        q.results_dir = out;
        q.out_dir = (fs::path(out) / "report").string();
        q.geometry_path = geometry_path;
        if (a.has("groundtruth")) q.groundtruth_path = a.str("groundtruth");
        q.tolerance_mm = kMissThresholdMm;
        q.max_images = kMaxMissImages;
        q.quiet = quiet;
        q.command = s["command"].get<std::string>();
        const QaReportOutcome r = write_qa_report(q);
        std::printf("  report: %s (%d pages, %d projection images)\n", r.pdf_path.c_str(), r.pages, r.images);
    }
    return 0;
}

}  // namespace lt
