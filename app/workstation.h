// The QA workstation's view, built with the UI core each frame (no GL here): the current
// projection with window/level and the tracking overlays, the trajectory plots (also
// scrubbers), scrubbing keys and playback, marking misses with notes (saved at every
// change), and the live success rate. Keys and buttons both produce an Action, carried out by
// apply(); the overlays are drawn by workstation_overlays. The GL side (window, backend, the
// frame loop) lives in view_session.cpp.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/annotations.h"
#include "app/ui/ui.h"
#include "app/workstation_data.h"
#include "app/workstation_layout.h"
#include "app/workstation_overlays.h"
#include "app/workstation_state.h"
#include "core/image.h"

namespace lt {

class Workstation {
public:
    using ProjectionLoader = std::function<ImageF(std::size_t projection_index)>;

    // annotations_path: where marks are saved (DIR/annotations.json); existing marks are
    // loaded first (InputError for a corrupt file: it is never overwritten).
    Workstation(SeriesData data, std::string annotations_path, ProjectionLoader loader);

    // One frame: handles keys/clicks/playback, then draws. now_s drives playback.
    void frame(ui::Context& ui, double now_s);
    // The one place a key's or a button's action is carried out (now_s: for playback).
    void apply(const Action& action, double now_s);

    std::size_t current_row() const { return current_; }
    void set_current_row(std::size_t row);
    const SeriesData& data() const { return data_; }
    const Annotations& annotations() const { return marks_; }
    // Why the last save of the marks failed (empty when they are on disk).
    const std::string& save_error() const { return save_error_; }
    const std::string& annotations_path() const { return annotations_path_; }

    // Images that changed since the last call, with their texture ids (upload them).
    std::vector<std::pair<int, const ImageF*>> take_image_updates();
    // Where the tracker's images of a projection come from (background tracking only).
    using ImagesLookup = std::function<std::shared_ptr<const TrackImages>(int projection_index)>;
    void set_images_lookup(ImagesLookup f) { images_lookup_ = std::move(f); }
    void set_status_line(std::string s) { status_line_ = std::move(s); }
    void set_frame_times(double ui_ms, double draw_ms) { times_.ui_ms = ui_ms, times_.draw_ms = draw_ms; }
    // Time the last frame() spent loading files (projections), so UI time can be told apart.
    double last_frame_load_ms() const { return times_.load_ms; }

    // Background tracking (view with the same inputs as track): progress shown in the header,
    // results arriving through apply_rows, and the panel's re-run controls.
    struct TrackingStatus {
        bool active = false;   // a background tracker exists
        bool running = false;
        std::size_t done = 0, total = 0, first = 0;
        std::size_t skipped = 0;  // follow: planned frames gone on without (dropped or unreadable)
        double seconds_per_projection = 0.0;
        std::string error;
        std::string where;  // where the tracker computes, e.g. "GL, in this window's context"
    };
    void set_tracking_status(const TrackingStatus& t) { tracking_ = t; }
    void apply_rows(const std::vector<TrackRow>& rows);
    struct RerunRequest {
        std::size_t first_index = 0;
        double window_scale = 3.0;
        int search_radius_px = 10;
    };
    void set_rerun_defaults(double window_scale, int search_radius_px) {
        rerun_settings_ = RerunSettings{float(window_scale), search_radius_px};
    }
    std::optional<RerunRequest> take_rerun_request();
    // "Export this projection" (E): the projection index to export after this frame is drawn.
    std::optional<int> take_export_request();
    void set_export_note(std::string s) { export_note_ = std::move(s); }  // shown under the button
    const ImageF& current_projection() const { return shown_.image; }
    const std::shared_ptr<const TrackImages>& current_track_images() const { return track_.images; }

    // A section of the side panel that a feature adds (e.g. 3D motion): a function of the UI
    // context, the series and the current row, drawn after the built-in sections each frame.
    using PanelSection = std::function<void(ui::Context& ui, const SeriesData& data, std::size_t current_row)>;
    void add_panel_section(PanelSection section) { sections_.push_back(std::move(section)); }

    using Toggles = OverlayToggles;
    Toggles toggles;

private:
    // The plots' series (gantry angle on x) and their ranges.
    struct PlotSeriesSet {
        std::vector<double> angle, u, v, tu, tv;  // angle: unwrapped along the scan (app/plot/axis.h)
        std::vector<std::uint8_t> breaks;         // 1: do not join row i to row i - 1 (not neighbouring frames)
        std::vector<double> marked_x, marked_u, marked_v, auto_x, auto_u, auto_v;
        // a_min is the axis's left end (the scan's first angle), a_max its right end: a_min > a_max for
        // a scan whose angles decrease.
        double u_min = 0, u_max = 1, v_min = 0, v_max = 1, a_min = 0, a_max = 1;
    };
    struct RerunSettings {
        float window_scale = 3.0f;
        int search_radius_px = 10;
    };
    struct FrameTimes {
        double ui_ms = 0.0, draw_ms = 0.0, load_ms = 0.0;
    };
    // The projection on screen: its pixels (or why they could not be read) and how they are shown.
    struct ShownProjection {
        std::size_t row = std::size_t(-1);  // the row loaded
        ImageF image;
        bool dirty = false;                 // not uploaded yet
        std::string error;
        ProjectionDisplay display;
    };
    // The tracker's images of the current projection and their window/level.
    struct ShownTrackImages {
        std::shared_ptr<const TrackImages> images;
        bool dirty = false;  // not uploaded yet
        TrackImageFits fits;
    };

    void load_current_projection();
    void refresh_track_images();
    void toggle_miss();
    void jump_to_miss(int direction, bool unsure = false);  // unsure: the tracker's weak / lost frames
    void save_marks();
    void rebuild_marker_series();
    void compute_ranges();
    void handle_keys(ui::Context& ui, double now_s);
    void draw_header(ui::Context& ui, const WorkstationLayout& L);
    void draw_image_view(ui::Context& ui, const WorkstationLayout& L);
    void draw_panel(ui::Context& ui, const WorkstationLayout& L, double now_s);
    void draw_navigation(ui::Context& ui, double now_s);
    void draw_overlay_switches(ui::Context& ui);
    void draw_misses(ui::Context& ui);
    void draw_tracking_controls(ui::Context& ui, double now_s);
    void draw_plots(ui::Context& ui, const WorkstationLayout& L);

    SeriesData data_;
    std::string annotations_path_;
    ProjectionLoader loader_;
    Annotations marks_;

    std::size_t current_ = 0;
    ShownProjection shown_;
    ImagesLookup images_lookup_;
    ShownTrackImages track_;
    PlaybackClock playback_;

    std::string note_;
    std::size_t note_row_ = std::size_t(-1);
    std::string save_error_;
    std::string status_line_;
    FrameTimes times_;

    PlotSeriesSet plots_;
    TrackingStatus tracking_;
    RerunSettings rerun_settings_;
    std::optional<RerunRequest> rerun_;
    std::optional<int> export_;
    std::string export_note_;
    std::vector<PanelSection> sections_;
};

}  // namespace lt
