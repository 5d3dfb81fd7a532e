// The QA workstation's view, built with the UI core each frame (no GL here): the current
// projection with window/level and the tracking overlays, the trajectory plots (also
// scrubbers), scrubbing keys and playback, marking misses with notes (saved at every
// change), and the live success rate. The GL side (window, backend) lives in cmd_view.cpp.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/annotations.h"
#include "app/ui/ui.h"
#include "app/workstation_data.h"
#include "core/image.h"

namespace lt {

inline constexpr int kProjectionTextureId = 1;
inline constexpr int kDrrWindowTextureId = 2;
inline constexpr int kIntensifiedTextureId = 3;
inline constexpr int kNccFirstTextureId = 4;
inline constexpr int kNccSecondTextureId = 5;

namespace palette {
inline constexpr ui::Color kMatchingWindow{0, 200, 255, 255};  // first search window (cyan)
inline constexpr ui::Color kTumourBox{255, 210, 0, 255};      // second search window (yellow)
inline constexpr ui::Color kTracked{255, 70, 200, 255};       // tracked centroid (magenta)
inline constexpr ui::Color kTruth{60, 230, 90, 255};          // ground truth (green)
inline constexpr ui::Color kMarkedMiss{255, 60, 60, 255};     // marked misses (red)
inline constexpr ui::Color kAutoMiss{255, 150, 0, 255};       // automatic misses (orange)
}  // namespace palette

// Where things go on a framebuffer of width x height at UI scale s.
struct WorkstationLayout {
    ui::Rect header, image_area, panel, plot_area;
    // Detector (c, r) pixel (c, r) covers [x0 + c*zoom, x0 + (c+1)*zoom) on screen.
    double x0 = 0, y0 = 0, zoom = 1;
    ui::Rect image_rect;  // the whole detector on screen

    static WorkstationLayout compute(int width, int height, int scale, int detector_cols, int detector_rows);
    ui::Rect to_screen(const RectI& det) const;
    void point_to_screen(double c, double r, int& x, int& y) const;  // pixel centre (c, r)
};

class Workstation {
public:
    using ProjectionLoader = std::function<ImageF(std::size_t projection_index)>;

    // annotations_path: where marks are saved (DIR/annotations.json); existing marks are
    // loaded first (InputError for a corrupt file: it is never overwritten).
    Workstation(SeriesData data, std::string annotations_path, ProjectionLoader loader);

    // One frame: handles keys/clicks/playback, then draws. now_s drives playback.
    void frame(ui::Context& ui, double now_s);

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
    void set_frame_times(double ui_ms, double draw_ms) { ui_ms_ = ui_ms, draw_ms_ = draw_ms; }
    // Time the last frame() spent loading files (projections), so UI time can be told apart.
    double last_frame_load_ms() const { return load_ms_; }

    // Background tracking (view with the same inputs as track): progress shown in the header,
    // results arriving through apply_rows, and the panel's re-run controls.
    struct TrackingStatus {
        bool active = false;   // a background tracker exists
        bool running = false;
        std::size_t done = 0, total = 0, first = 0;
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
        rerun_window_scale_ = float(window_scale), rerun_radius_px_ = search_radius_px;
    }
    std::optional<RerunRequest> take_rerun_request();
    // "Export this projection" (E): the projection index to export after this frame is drawn.
    std::optional<int> take_export_request();
    void set_export_note(std::string s) { export_note_ = std::move(s); }  // shown under the button
    const ImageF& current_projection() const { return image_; }
    const std::shared_ptr<const TrackImages>& current_track_images() const { return track_images_; }

    struct Toggles {
        bool matching_window = true, tumour_box = true, centroid = true, truth = true, auto_window = true;
        bool drr_blend = false, drr_checker = false, intensified = false, ncc_first = false, ncc_second = false;
    } toggles;

private:
    void load_current_projection();
    void refresh_track_images();
    void toggle_miss();
    void save_marks();
    void rebuild_marker_series();
    void compute_ranges();
    void draw_tracking_controls(ui::Context& ui);
    void handle_keys(ui::Context& ui, double now_s);
    void draw_image_view(ui::Context& ui, const WorkstationLayout& L);
    void draw_panel(ui::Context& ui, const WorkstationLayout& L, double now_s);
    void draw_plots(ui::Context& ui, const WorkstationLayout& L);

    SeriesData data_;
    std::string annotations_path_;
    ProjectionLoader loader_;
    Annotations marks_;

    std::size_t current_ = 0;
    std::size_t loaded_ = std::size_t(-1);
    ImageF image_;
    bool image_dirty_ = false;
    ImagesLookup images_lookup_;
    std::shared_ptr<const TrackImages> track_images_;
    bool track_images_dirty_ = false;
    float drr_level_ = 0.f, drr_window_ = 1.f, int_level_ = 0.f, int_window_ = 1.f;
    float ncc1_level_ = 0.5f, ncc1_window_ = 1.f, ncc2_level_ = 0.5f, ncc2_window_ = 1.f;
    std::string image_error_;
    float level_ = 0.f, window_ = 1.f, auto_level_ = 0.f, auto_window_ = 1.f;
    float image_min_ = 0.f, image_max_ = 1.f;

    bool playing_ = false;
    double play_clock_s_ = 0.0, last_now_s_ = 0.0;

    std::string note_;
    std::size_t note_row_ = std::size_t(-1);
    std::string save_error_;
    std::string status_line_;
    double ui_ms_ = 0.0, draw_ms_ = 0.0, load_ms_ = 0.0;

    // Plot series (angle on x).
    std::vector<double> angle_, u_, v_, tu_, tv_;  // angle_: unwrapped along the scan (plot x)
    std::vector<std::uint8_t> plot_breaks_;        // 1: do not join row i to row i - 1
    std::vector<double> marked_x_, marked_u_, marked_v_, auto_x_, auto_u_, auto_v_;
    TrackingStatus tracking_;
    float rerun_window_scale_ = 3.0f;
    int rerun_radius_px_ = 10;
    std::optional<RerunRequest> rerun_;
    std::optional<int> export_;
    std::string export_note_;

    double u_min_ = 0, u_max_ = 1, v_min_ = 0, v_max_ = 1, a_min_ = 0, a_max_ = 1;
};

}  // namespace lt
