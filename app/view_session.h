// One `lungtrack view` session: the window and its GL context, the UI and its GL backend, the
// workstation, and (with --ct/--tumor) the background tracker. Each frame pumps the tracker
// (its results into the workstation, track.csv when a run ends), builds and draws the UI, and
// carries out what the frame asked for: a scripted screenshot, an export, a re-run.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "app/frame_feed.h"
#include "app/report.h"
#include "app/window.h"
#include "app/workstation.h"
#include "app/workstation_script.h"
#include "app/workstation_tracking.h"
#include "core/geometry.h"
#include "renderer/scene.h"
#include "tracking/tracker.h"

namespace lt {

class UiGlBackend;

struct ViewSessionOptions {
    std::string results;             // the results folder (track.csv, annotations.json, export/)
    const CbctGeometry* geometry = nullptr;
    std::vector<TruthPoint> truth;   // for track.csv's truth columns (may be empty)
    const Scene* scene = nullptr;    // null: no background tracker
    bool tracker_on_gl = true;       // the tracker's compute passes in the window's context
    bool track_at_start = false;     // no track.csv yet: track everything first
    FollowOptions follow;            // --follow: track the frames as the scan writes them
    TrackerOptions tracker;
    std::unique_ptr<ScriptPlayer> script;  // null: a person drives the window
    std::string screenshot_path;     // saved at the end (after the script, or the third frame)
    int forced_ui_scale = 0;         // 0: the window's HiDPI scale
    WindowOptions window;
};

class ViewSession {
public:
    // Opens the window (GlError when no GL 4.5 core context). `ws` must outlive the session.
    ViewSession(Workstation& ws, ViewSessionOptions opts);
    ~ViewSession();
    ViewSession(const ViewSession&) = delete;
    ViewSession& operator=(const ViewSession&) = delete;

    // Runs frames until the window closes, the script quits or the final screenshot is taken;
    // then stops the tracker and prints the frame-time summary.
    void run();

private:
    struct FrameStats {
        std::vector<double> build_ms, draw_ms, load_ms;
    };
    // Returns true when this was the last frame.
    bool frame();
    void pump_tracker();
    void write_track_csv();
    void export_projection(int index, int fb_width, int fb_height);
    void rerun(const Workstation::RerunRequest& request);
    void print_stats() const;

    Workstation& ws_;
    ViewSessionOptions opts_;
    std::string csv_path_;
    Window win_;
    std::unique_ptr<GlContext> gl_;
    std::unique_ptr<BackgroundTracker> tracker_;
    // True from the start when tracking at once, not read from running(): a fast tracker may
    // finish before the first frame, and the frame that sees it stopped writes track.csv.
    bool was_running_ = false;
    ui::Context ui_;
    std::unique_ptr<UiGlBackend> backend_;
    FrameStats stats_;
    long frame_no_ = 0;
};

}  // namespace lt
