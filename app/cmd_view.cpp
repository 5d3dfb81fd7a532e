// `lungtrack view`: the QA workstation window over the results of `lungtrack track`. Here the
// options and inputs are read and checked (all before a window opens); the window's frames are
// a ViewSession's.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/backend_args.h"
#include "app/geometry_args.h"
#include "app/args.h"
#include "app/commands.h"
#include "app/motion3d_panel.h"
#include "app/results_inputs.h"
#include "app/setup_pose_step.h"
#include "app/track_csv.h"
#include "app/view_session.h"
#include "app/workstation.h"
#include "app/workstation_script.h"
#include "app/workstation_tracking.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"
#include "io/case_inputs.h"
#include "io/groundtruth.h"
#include "io/projection_io.h"
#include "renderer/attenuation.h"
#include "renderer/scene.h"

namespace lt {

namespace {

// The truth as the written track.csv gets it: matched to the geometry, or none (the view still
// shows what matches).
std::vector<TruthPoint> truth_for_csv(const std::string& path, const std::vector<GroundTruthRow>& truth,
                                      const CbctGeometry& geometry) {
    if (truth.empty()) return {};
    try {
        return match_truth(path, truth, geometry);
    } catch (const InputError&) {
        return {};
    }
}

WindowOptions window_options(const Args& args, const std::string& results, bool unattended) {
    WindowOptions wo;
    wo.width = args.int_or("width", 1600, 320, 8192);
    wo.height = args.int_or("height", 1000, 240, 8192);
    wo.title = "lungtrack view - " + results;
    wo.visible = !args.flag("hidden");
    wo.vsync = !unattended;
    return wo;
}

// --follow: the frames are tracked as the scan writes them (app/frame_feed.h).
FollowOptions follow_options(const Args& args, bool with_tracker) {
    FollowOptions follow;
    follow.follow = args.flag("follow");
    if (follow.follow && !with_tracker) throw UsageError("view --follow: give --ct and --tumor (the view tracks the scan)");
    if (args.has("timeout-s") && !follow.follow) throw UsageError("option --timeout-s: only with --follow");
    follow.timeout_s = args.number_or("timeout-s", follow.timeout_s, 0.01, 86400.0);
    return follow;
}

// The tracker's knobs the view offers on its command line (the rest are the defaults).
TrackerOptions view_tracker_options(const Args& args) {
    TrackerOptions topt;
    topt.window_scale = args.number_or("window-scale", topt.window_scale, 1.2, 6.0);
    topt.search_radius_px = args.int_or("search-radius-px", topt.search_radius_px, 0, 256);
    topt.breathing_reference = args.on_off_or("breathing-reference", topt.breathing_reference);
    return topt;
}

// The background tracker's scene: CT and tumour read, posed as track poses them, the window
// titled with the case.
// Not following, the pose is the results' own when they were made from these inputs
// (`same_inputs`, summary.json), else registered.
std::unique_ptr<Scene> tracking_scene(const Args& args, const CbctGeometry& geometry, const std::string& ct_path,
                                      const std::string& tumor_path, bool following, const std::string& results,
                                      const nlohmann::json& summary, bool same_inputs, WindowOptions& window) {
    CaseInfo case_info;
    VolumeF ct = read_ct_input(ct_path, args.str_or("series", ""), &case_info);
    VolumeU8 label = read_tumor_input(tumor_path, args.str_or("structure", ""), ct, case_info);
    if (!following)  // following, the frames are not there yet to register on
        results_or_registered_setup_pose(args, geometry, ct, label, summary,
                                         (std::filesystem::path(results) / "summary.json").string(), same_inputs);
    else if (args.has("register-pose") && parse_register_pose(args.str("register-pose")) == RegisterPose::On)
        throw UsageError("option --register-pose on: not with --follow (the registration reads projections before tracking)");
    // The bone volume only when the breathing reference will read it.
    auto scene = std::make_unique<Scene>(make_scene(ct, label, kMuWaterPerMm, view_tracker_options(args).breathing_reference));
    if (!case_title(case_info).empty()) window.title = "lungtrack view - " + case_title(case_info) + " - " + results;
    return scene;
}

// Whether --OPTION (series, structure) is what the results chose (summary.json "settings").
bool same_choice(const Args& args, const nlohmann::json& remembered, const char* option) {
    const nlohmann::json* st = remembered.contains("settings") && remembered["settings"].is_object() ? &remembered["settings"] : nullptr;
    const std::string recorded = st && st->contains(option) && (*st)[option].is_string() ? (*st)[option].get<std::string>() : "";
    return args.str_or(option, "") == recorded;
}

}  // namespace

int cmd_view(const CommandArgs& argv) {
    const Args args(argv,
                    {"results", "out", "geometry", "groundtruth", "tolerance-mm", "script", "screenshot", "width",
                     "height", "ui-scale", "ct", "series", "tumor", "structure", "isocenter-mm", "backend", "window-scale", "search-radius-px",
                     "breathing-reference", "register-pose", "timeout-s"},
                    {"hidden", "follow"});
    if (args.has("results") && args.has("out") && args.str("results") != args.str("out"))
        throw UsageError("view: give the results folder once (--results or --out)");
    const std::string results = args.has("results") ? args.str("results") : args.str("out");
    // Inputs the results remember (summary.json) unless given here; app/results_inputs.h.
    std::vector<std::string> warnings;
    const auto remembered = read_summary_json(results);
    bool same[3] = {false, false, false};  // geometry, ct, tumour: the files the results were made from
    const std::string geometry_path = *remembered_input(args, "geometry", remembered, results, true, warnings, &same[0]);
    const auto groundtruth_path = remembered_input(args, "groundtruth", remembered, results, false, warnings);
    const auto ct_path = remembered_input(args, "ct", remembered, results, false, warnings, &same[1]);
    const auto tumor_path = remembered_input(args, "tumor", remembered, results, false, warnings, &same[2]);
    for (const auto& w : warnings) std::fprintf(stderr, "lungtrack view: warning: %s\n", printable(w).c_str());
    const double tolerance_mm = args.number_or("tolerance-mm", 2.0, 0.0, 1000.0);
    WindowOptions window = window_options(args, results, args.has("script") || !args.str_or("screenshot", "").empty());
    const int forced_scale = args.int_or("ui-scale", 0, 1, 8);
    const bool with_tracker = ct_path.has_value();
    if (with_tracker != tumor_path.has_value()) throw UsageError("view: --ct and --tumor go together");
    // gl: the window's own context runs the tracker's compute passes between frames (one context
    // for compute and UI); cpu: the tracker runs on a background thread; auto (the default): gl,
    // or cpu with a notice when the GL passes cannot run in the window's context.
    const BackendAsk backend_ask = parse_backend(args, BackendAsk::Auto);
    const TrackerOptions topt = view_tracker_options(args);

    const FollowOptions follow = follow_options(args, with_tracker);
    if (follow.follow) wait_for_path(geometry_path, follow);

    // All inputs are read and checked before a window opens.
    const CbctGeometry geometry = read_geometry_arg(args, geometry_path);
    const std::string csv_path = results + "/track.csv";
    const bool have_csv = !follow.follow && std::filesystem::exists(csv_path);  // following: a new track
    if (!have_csv && !with_tracker)
        throw InputError(csv_path, "missing (run 'lungtrack track' first, or give --ct and --tumor to track here)");
    std::vector<TrackRow> rows = have_csv ? read_track_csv(csv_path) : pending_rows(geometry);
    std::vector<GroundTruthRow> truth;
    if (groundtruth_path) truth = read_groundtruth_csv(*groundtruth_path);
    std::unique_ptr<Scene> scene;
    // The same plan as well: the series and structure the results chose (summary.json settings).
    const bool same_plan = same[0] && same[1] && same[2] && same_choice(args, remembered, "series") &&
                           same_choice(args, remembered, "structure");
    if (with_tracker)
        scene = tracking_scene(args, geometry, *ct_path, *tumor_path, follow.follow, results, remembered, same_plan, window);
    std::unique_ptr<ScriptPlayer> script;
    if (args.has("script")) script = std::make_unique<ScriptPlayer>(read_script(args.str("script")));
    const std::string screenshot_path = args.str_or("screenshot", "");
    if (with_tracker) create_output_folder(results);

    ViewSessionOptions so;
    so.results = results;
    so.geometry = &geometry;
    so.truth = truth_for_csv(groundtruth_path.value_or(""), truth, geometry);
    so.scene = scene.get();
    so.tracker_on_gl = backend_ask != BackendAsk::Cpu;
    so.tracker_gl_required = backend_ask == BackendAsk::Gl;
    so.track_at_start = with_tracker && !have_csv;
    so.follow = follow;
    so.tracker = topt;
    so.screenshot_path = screenshot_path;
    so.forced_ui_scale = forced_scale;
    so.window = window;
    so.script = std::move(script);

    SeriesData data(geometry, std::move(rows), truth, tolerance_mm);
    Workstation ws(std::move(data), results + "/annotations.json",
                   [geometry](std::size_t index) { return load_projection(geometry, index); });
    ws.add_panel_section(motion3d_panel_section(std::move(truth)));  // LR/AP/SI against time (issue #13)
    ws.set_status_line("results: " + std::filesystem::path(results).filename().string());
    ws.set_rerun_defaults(topt.window_scale, topt.search_radius_px);
    ViewSession session(ws, std::move(so));
    session.run();
    return 0;
}

}  // namespace lt
