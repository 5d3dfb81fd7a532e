// `lungtrack track`: the two-stage NCC tracker over a CBCT series (DESIGN.md command line).
// Writes DIR/track.csv and DIR/summary.json (atomically; the summary remembers the inputs and
// settings), and with --report the QA report (app/qa_report.h) into DIR/report/. Ground truth
// only scores. The projections are read on a thread of their own (app/frame_feed.h); with
// --follow they are tracked as the scan writes them (issue #15), each row also appended to
// DIR/track.live.csv as it is found, and the latency from a file's completion to its row is
// measured.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <map>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/args.h"
#include "app/backend_args.h"
#include "app/commands.h"
#include "app/frame_feed.h"
#include "app/geometry_args.h"
#include "app/qa_report.h"
#include "app/results_inputs.h"
#include "app/setup_pose_step.h"
#include "app/track_pipeline.h"
#include "app/track_csv.h"
#include "app/track_motion3d.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"
#include "io/case_inputs.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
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

// What the command line asks for, checked before anything is read.
struct TrackRequest {
    std::string ct_path, tumor_path, geometry_path, out, groundtruth_path;
    BackendChoice choice;
    std::optional<DrrMethod> method;  // "auto" (nullopt): default_tracking_drr_method, as the view's tracker
    TrackerOptions topt;
    FollowOptions follow;
    bool report = false, quiet = false;
};

TrackRequest parse_track_request(const Args& a) {
    TrackRequest q;
    q.ct_path = a.str("ct");
    q.tumor_path = a.str("tumor");
    q.geometry_path = a.str("geometry");
    q.out = a.str("out");
    if (q.out.empty()) throw UsageError("option --out: empty folder name");
    q.groundtruth_path = a.str_or("groundtruth", "");
    q.choice.kind = resolve_backend(parse_backend(a, BackendAsk::Cpu), "track");
    TrackerOptions& t = q.topt;
    t.window_scale = a.number_or("window-scale", t.window_scale, 1.2, 6.0);
    t.search_radius_px = a.int_or("search-radius-px", t.search_radius_px, 0, 256);
    t.recover_below_cc = a.number_or("recover-below-cc", t.recover_below_cc, -1.0, 1.0);
    t.motion_margin_mm = a.number_or("motion-margin-mm", t.motion_margin_mm, 0.0, 100.0);
    if (a.has("intensification")) t.intensification = parse_intensification(a.str("intensification"));
    t.breathing_reference = a.on_off_or("breathing-reference", t.breathing_reference);
    q.method = parse_drr_method(a, "drr-method", "auto", q.choice.kind, true);
    q.choice.step_vox = a.number_or("step-vox", 1.0, 0.05, 4.0);
    parse_ncc(a, q.choice);
    q.follow.follow = a.flag("follow");
    if (a.has("timeout-s") && !q.follow.follow) throw UsageError("option --timeout-s: only with --follow");
    q.follow.timeout_s = a.number_or("timeout-s", q.follow.timeout_s, 0.01, 86400.0);
    q.report = a.flag("report");
    q.quiet = a.flag("quiet");
    return q;
}

// The case, read and checked before anything is written.
struct TrackCase {
    CbctGeometry geometry;
    CaseInfo case_info;
    std::vector<TruthPoint> truth;
    std::size_t n = 0;  // projections to track
    VolumeF ct;          // the plan (app/track_pipeline.h poses it when the registration's pose is kept)
    VolumeU8 label;
    RegisterPose register_pose = RegisterPose::Off;  // batch: the registration runs alongside the first frames
    nlohmann::json setup_pose;  // summary.json "setup_pose"
    double waited_s = 0.0;  // follow: waiting for the scan's geometry (not setup)
};

// Following, no setup registration: it reads projections the scan has not written yet.
nlohmann::json follow_setup_pose(const Args& a) {
    if (a.has("register-pose") && parse_register_pose(a.str("register-pose")) == RegisterPose::On)
        throw UsageError("option --register-pose on: not with --follow (the registration reads projections before tracking)");
    nlohmann::json j = setup_pose_json(PoseRegistration{}, RegisterPose::Off);
    // Honest rather than late: the registration needs frames spread over the whole arc, and a
    // pose found once they are in would change rows already written live.
    j["note"] = "not registered: --follow writes each row as its frame arrives, and the registration needs frames "
                "spread over the whole arc (a pose found then would change rows already written); track the finished "
                "scan for registered results";
    return j;
}

void read_truth(const TrackRequest& q, TrackCase& c) {
    if (!q.groundtruth_path.empty())
        c.truth = match_truth(q.groundtruth_path, read_groundtruth_csv(q.groundtruth_path), c.geometry);
}

void count_projections(const Args& a, TrackCase& c) {
    c.n = c.geometry.projections.size();
    if (a.has("max-projections")) c.n = std::min(c.n, std::size_t(a.int_or("max-projections", int(c.n), 1, 1 << 20)));
}

// The case read and checked before anything is written; following, and with GL, the tracker
// made too (so `--backend gl` without GL fails before the registration's work). Batch: the
// scene is the plan's; the setup registration starts beside it (app/track_pipeline.h).
// `c` is filled in place: the tracker keeps the address of its geometry.
void read_track_case(const Args& a, TrackRequest& q, TrackCase& c, std::unique_ptr<TrackerStack>& stack) {
    // Following, the scene is built first and then the scan awaited, so the frames find the
    // tracker ready; in batch the geometry, the quickest to check, is read first.
    if (!q.follow.follow) c.geometry = read_geometry_arg(a, q.geometry_path);
    c.ct = read_ct_input(q.ct_path, a.str_or("series", ""), &c.case_info);
    c.label = read_tumor_input(q.tumor_path, a.str_or("structure", ""), c.ct, c.case_info);
    q.choice.drr_method = q.method ? *q.method : default_tracking_drr_method(c.ct.grid);
    if (q.follow.follow) {
        c.setup_pose = follow_setup_pose(a);
        stack = make_tracker_stack(c.ct, c.label, c.geometry, q.choice, q.topt);  // c.geometry is read into below
        std::printf("track: ready, following %s\n", q.geometry_path.c_str());
        std::fflush(stdout);
        const auto t0 = Clock::now();
        wait_for_path(q.geometry_path, q.follow);  // the scan may not have started yet
        c.waited_s = seconds_since(t0);
        c.geometry = read_geometry_arg(a, q.geometry_path);
        count_projections(a, c);
        read_truth(q, c);
    } else {
        read_truth(q, c);  // every input checked before the registration's work
        count_projections(a, c);
        c.register_pose = register_pose_mode(a);
        if (c.register_pose == RegisterPose::On && c.n < 4)
            throw UsageError("--register-pose on: fewer than 4 projections to register on (" + std::to_string(c.n) + ")");
        if (c.register_pose == RegisterPose::Off) c.setup_pose = setup_pose_json(PoseRegistration{}, RegisterPose::Off);
        // GL: its context made now, so a machine without GL fails before the registration's work.
        if (q.choice.kind != BackendKind::Cpu) stack = make_tracker_stack(c.ct, c.label, c.geometry, q.choice, q.topt);
    }
}

// The summary's scores against the ground truth.
nlohmann::json groundtruth_block(const TrackCase& c, const TrackRun& run, const std::string& path) {
    std::vector<double> errors;
    nlohmann::json misses = nlohmann::json::array();
    for (const TrackResult& r : run.results) {
        const TruthPoint& t = c.truth[r.index];
        const double e = error_at_iso_mm(c.geometry, r.u_px, r.v_px, t.u_px, t.v_px);
        errors.push_back(e);
        if (!(e <= kMissThresholdMm))
            misses.push_back({{"index", r.index}, {"angle_deg", r.angle_deg}, {"error_mm", num(e)}, {"status", track_status_name(r.status)}});
    }
    const ErrorSummary es = summarize_errors(errors);
    return {{"file", path},           {"scored", es.scored},           {"within_1mm", es.within_1mm},
            {"within_2mm", es.within_2mm}, {"within_3mm", es.within_3mm}, {"median_mm", num(es.median_mm)},
            {"p95_mm", num(es.p95_mm)}, {"max_mm", num(es.max_mm)},    {"miss_threshold_mm", kMissThresholdMm},
            {"misses", misses}};
}

// Timings, and with --follow the latency and how the scan ended.
void add_timings(nlohmann::json& s, const TrackRun& run, double setup_s, const TrackRequest& q, std::size_t planned) {
    const StageTimes& t = run.sum;
    s["timings_s"] = {{"setup", setup_s},           {"load_projections", run.load_s}, {"wait_for_frames", run.wait_s},
                      {"drr", t.drr_s},             {"first_search", t.first_search_s}, {"intensify", t.intensify_s},
                      {"second_search", t.second_search_s}, {"tracking", run.track_s}, {"total", setup_s + run.track_s},
                      {"first_result", num(run.first_result_s)}};
    if (run.pose) {
        // The registration ran beside the first frames: its wall time (not on the total's path
        // unless the tracker waited for it) and the frames tracked on the plan meanwhile.
        s["timings_s"]["setup_pose"] = run.pose->time_s;
        s["timings_s"]["wait_for_setup_pose"] = run.pose_wait_s;
        s["timings_s"]["first_provisional_result"] = num(run.first_provisional_s);
    }
    if (!q.follow.follow) return;
    const std::vector<double>& l = run.latency_ms;
    s["latency_ms"] = {{"p50", num(percentile(l, 50.0))}, {"p95", num(percentile(l, 95.0))},
                       {"max", num(l.empty() ? NAN : *std::max_element(l.begin(), l.end()))}, {"frames", l.size()}};
    nlohmann::json skipped = nlohmann::json::array();
    for (const SkippedFrame& k : run.skipped) skipped.push_back({{"index", k.index}, {"reason", k.reason}});
    const std::string all = run.skipped.empty() ? "all planned frames tracked" : "every planned frame tracked or skipped";
    s["follow"] = {{"planned_frames", planned}, {"tracked_frames", run.results.size()}, {"timeout_s", q.follow.timeout_s},
                   {"skip_after_s", q.follow.skip_after_s}, {"skipped_frames", skipped},
                   {"ended", run.ended_early.empty() ? all : run.ended_early}};
}

nlohmann::json track_summary(const CommandArgs& argv, const Args& a, const TrackRequest& q, const TrackCase& c,
                             const TrackRun& run, const ComputeBackend& backend, double setup_s) {
    nlohmann::json s;
    s["format"] = "lungtrack-track-summary";
    s["version"] = 1;
    s["backend"] = backend.name();
    s["projections"] = run.results.size();
    s["status_counts"] = run.status_counts;
    s["untrusted_runs"] = untrusted_runs(run.results);
    // Frames with no position in track.csv (nothing found, or rejected: the evidence was against it).
    s["frames_without_position"] = std::count_if(run.results.begin(), run.results.end(), [](const TrackResult& r) {
        return !(std::isfinite(r.u_px) && std::isfinite(r.v_px));
    });
    s["full_searches"] = run.full_searches;
    s["setup_pose"] = c.setup_pose;
    const TrackerOptions& t = q.topt;
    s["options"] = {{"window_scale", t.window_scale},         {"search_radius_px", t.search_radius_px},
                    {"intensification", to_string(t.intensification)}, {"recover_below_cc", t.recover_below_cc},
                    {"motion_margin_mm", t.motion_margin_mm}, {"drr_method", to_string(q.choice.drr_method)},
                    {"step_vox", q.choice.step_vox},          {"ncc", ncc_name(q.choice)},
                    {"breathing_reference", t.breathing_reference}};
    add_timings(s, run, setup_s, q, c.n);
    // What the results remember, so `report`/`view --results DIR` need nothing else (app/results_inputs.h).
    s["software"] = {{"name", "lungtrack"}, {"version", LT_VERSION}};
    s["command"] = command_line("track", argv);
    s["case"] = {{"patient_id", c.case_info.patient_id}, {"series_description", c.case_info.series_description}};
    s["device"] = q.choice.kind == BackendKind::Gl ? backend.name() : cpu_description();
    s["inputs"] = describe_inputs({{"ct", q.ct_path}, {"tumor", q.tumor_path}, {"geometry", q.geometry_path},
                                   {"groundtruth", q.groundtruth_path}});
    s["settings"] = tracker_settings(t);
    s["settings"].update(s["options"]);
    s["settings"]["backend"] = q.choice.kind == BackendKind::Gl ? "gl" : "cpu";
    if (a.has("series")) s["settings"]["series"] = a.str("series");
    const glm::dvec3& iso = c.geometry.isocenter_mm;
    if (a.has("isocenter-mm")) s["settings"]["isocenter_mm"] = {iso.x, iso.y, iso.z};
    if (a.has("structure")) s["settings"]["structure"] = a.str("structure");
    if (!c.truth.empty()) s["groundtruth"] = groundtruth_block(c, run, q.groundtruth_path);
    return s;
}

// The console's account: time per stage in all and per frame (the budget a live scan has), statuses, scores.
void print_track_console(const nlohmann::json& s, const TrackRun& run, const TrackRequest& q, double setup_s,
                         const Motion3dOutputs& m3) {
    const std::size_t n = run.results.size();
    const StageTimes& t = run.sum;
    std::printf("track: %zu projections in %.1f s (setup %.1f s; drr %.1f, first %.1f, intensify %.1f, second %.1f, load %.1f)\n",
                n, setup_s + run.track_s, setup_s, t.drr_s, t.first_search_s, t.intensify_s, t.second_search_s, run.load_s);
    if (n > 0) {
        const double k = 1000.0 / double(n);
        std::printf("  per frame: %.1f ms (drr %.1f, first %.1f, intensify %.1f, second %.1f; load %.1f on its own thread, "
                    "waited %.1f); first result %.2f s after start\n",
                    k * run.track_s, k * t.drr_s, k * t.first_search_s, k * t.intensify_s, k * t.second_search_s,
                    k * run.load_s, k * run.wait_s, run.first_result_s);
    }
    if (run.pose)
        std::printf("  setup registration alongside the tracker: %zu frames tracked on the plan meanwhile, %zu tracked again "
                    "on the posed plan, %.2f s waited for it\n",
                    run.provisional, run.retracked, run.pose_wait_s);
    if (s.contains("latency_ms")) {
        const auto& l = s["latency_ms"];
        auto ms = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : NAN; };
        std::printf("  latency (file complete -> row written): p50 %.1f ms, p95 %.1f ms, max %.1f ms over %zu frames\n",
                    ms(l["p50"]), ms(l["p95"]), ms(l["max"]), run.latency_ms.size());
    }
    for (const SkippedFrame& k : run.skipped)
        std::fprintf(stderr, "lungtrack track: frame %zu skipped, a later one came and it did not read within %.1f s (%s)\n",
                     k.index, q.follow.skip_after_s, printable(k.reason).c_str());
    if (!run.ended_early.empty()) std::fprintf(stderr, "lungtrack track: %s\n", run.ended_early.c_str());
    for (const auto& [k, v] : run.status_counts) std::printf("  %s: %d\n", k.c_str(), v);
    std::printf("  without a position: %d\n", s["frames_without_position"].get<int>());
    if (s.contains("groundtruth")) {
        const auto& gt = s["groundtruth"];
        std::printf("  within 1/2/3 mm: %.1f%% / %.1f%% / %.1f%%, median %.2f mm, p95 %.2f mm, misses %zu\n",
                    100.0 * gt["within_1mm"].get<double>(), 100.0 * gt["within_2mm"].get<double>(),
                    100.0 * gt["within_3mm"].get<double>(), gt["median_mm"].is_number() ? gt["median_mm"].get<double>() : NAN,
                    gt["p95_mm"].is_number() ? gt["p95_mm"].get<double>() : NAN, gt["misses"].size());
    }
    std::printf("%s\n", motion3d_console_line(m3).c_str());
    const char* o = q.out.c_str();
    std::printf("  results: %s/track.csv, %s/summary.json, %s/trajectory3d.csv\n", o, o, o);
}

// The QA report of these results, as `lungtrack report` makes it.
void write_track_report(const TrackRequest& q, const std::string& command) {
    QaReportRequest r;
    r.results_dir = q.out;
    r.out_dir = (fs::path(q.out) / "report").string();
    r.geometry_path = q.geometry_path;
    if (!q.groundtruth_path.empty()) r.groundtruth_path = q.groundtruth_path;
    r.tolerance_mm = kMissThresholdMm;
    r.max_images = kMaxMissImages;
    r.quiet = q.quiet;
    r.command = command;
    const QaReportOutcome o = write_qa_report(r);
    std::printf("  report: %s (%d pages, %d projection images)\n", o.pdf_path.c_str(), o.pages, o.images);
}

}  // namespace

int cmd_track(const CommandArgs& argv) {
    const auto t_start = Clock::now();
    const Args a(argv,
                 {"ct", "series", "tumor", "structure", "geometry", "isocenter-mm", "out", "groundtruth", "backend",
                  "window-scale", "search-radius-px", "intensification", "drr-method", "step-vox", "ncc",
                  "max-projections", "recover-below-cc", "motion-margin-mm", "timeout-s", "register-pose",
                  "breathing-reference"},
                 {"report", "quiet", "follow"});
    TrackRequest q = parse_track_request(a);
    TrackCase c;
    std::unique_ptr<TrackerStack> stack;  // one tracker, two compute backends: the CPU one is the GL one's reference
    read_track_case(a, q, c, stack);
    TrackPlan plan{&c.geometry, c.n, std::move(c.ct), std::move(c.label), q.choice, q.topt};
    // The setup registration beside the first frames (app/track_pipeline.h); it reads the plan
    // until it is done, and the plan is posed only after that.
    std::future<PoseRegistration> registration;
    PoseSource pose;
    if (c.register_pose != RegisterPose::Off) {
        registration = start_setup_registration(c.geometry, c.n, plan.ct, plan.label);
        pose.ready = [&registration] { return registration.wait_for(std::chrono::seconds(0)) == std::future_status::ready; };
        pose.get = [&registration, mode = c.register_pose] {
            PoseRegistration r = registration.get();
            check_setup_pose(r, mode);
            return r;
        };
    }
    if (!stack) stack = make_tracker_stack(plan.ct, plan.label, c.geometry, plan.choice, plan.topt);  // beside the registration
    const double setup_s = seconds_since(t_start) - c.waited_s;

    create_output_folder(q.out);
    PipelineOptions po;
    po.follow = q.follow;
    if (q.follow.follow) po.live_path = (fs::path(q.out) / "track.live.csv").string();
    po.quiet = q.quiet;
    po.start = t_start;
    po.not_counted_s = c.waited_s;
    const TrackRun run = run_tracking(plan, stack, pose, po);
    if (run.pose) {
        c.setup_pose = report_setup_pose(*run.pose, c.register_pose);
        c.setup_pose["tracked_while_registering"] = run.provisional;
        c.setup_pose["tracked_again"] = run.retracked;
    }
    const ComputeBackend& backend = *stack->backend;

    nlohmann::json s = track_summary(argv, a, q, c, run, backend, setup_s);
    // The tumour's 3D motion from the trusted 2D positions (issue #13).
    const Motion3dOutputs m3 = motion3d_outputs(c.geometry, run.results, stack->scene.tumor_centroid_mm, q.groundtruth_path);
    s["motion3d"] = m3.block;
    if (!m3.scores.is_null()) s["motion3d_groundtruth"] = m3.scores;
    write_text_atomically((fs::path(q.out) / "trajectory3d.csv").string(), m3.csv);
    write_text_atomically((fs::path(q.out) / "track.csv").string(), track_csv(run.results, c.truth, c.geometry));
    write_text_atomically((fs::path(q.out) / "summary.json").string(), s.dump(2) + "\n");
    print_track_console(s, run, q, setup_s, m3);
    if (q.report) write_track_report(q, s["command"].get<std::string>());
    return 0;
}

}  // namespace lt
