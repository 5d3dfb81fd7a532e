#include "app/workstation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "app/format.h"
#include "app/plot/axis.h"
#include "app/ui/font.h"
#include "core/errors.h"
#include "io/projection_io.h"

namespace lt {

namespace {
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

void minmax_finite(const std::vector<double>& a, double& lo, double& hi) {
    for (double v : a)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
}
}  // namespace

// ------------------------------------------------------------------ layout

WorkstationLayout WorkstationLayout::compute(int W, int H, int s, int cols, int rows) {
    WorkstationLayout L;
    const int panel_w = std::min(380 * s, W / 3);
    L.panel = ui::Rect{W - panel_w, 0, panel_w, H};
    const int left_w = W - panel_w;
    L.header = ui::Rect{0, 0, left_w, 26 * s};
    const int plot_h = std::min(2 * 150 * s + 3 * 4 * s, H / 3);
    L.plot_area = ui::Rect{0, H - plot_h, left_w, plot_h};
    L.image_area = ui::Rect{0, L.header.h, left_w, std::max(1, H - L.header.h - plot_h)};
    cols = std::max(1, cols);
    rows = std::max(1, rows);
    L.zoom = std::min(double(L.image_area.w) / cols, double(L.image_area.h) / rows);
    L.x0 = std::floor(L.image_area.x + (L.image_area.w - cols * L.zoom) / 2);
    L.y0 = std::floor(L.image_area.y + (L.image_area.h - rows * L.zoom) / 2);
    L.image_rect = L.to_screen(RectI{0, 0, cols, rows});
    return L;
}

ui::Rect WorkstationLayout::to_screen(const RectI& d) const {
    const int x = int(std::floor(x0 + d.x * zoom)), y = int(std::floor(y0 + d.y * zoom));
    const int x1 = int(std::floor(x0 + (d.x + d.w) * zoom)), y1 = int(std::floor(y0 + (d.y + d.h) * zoom));
    return ui::Rect{x, y, x1 - x, y1 - y};
}

void WorkstationLayout::point_to_screen(double c, double r, int& x, int& y) const {
    x = int(std::floor(x0 + (c + 0.5) * zoom));
    y = int(std::floor(y0 + (r + 0.5) * zoom));
}

// ------------------------------------------------------------------ set-up

Workstation::Workstation(SeriesData data, std::string annotations_path, ProjectionLoader loader)
    : data_(std::move(data)), annotations_path_(std::move(annotations_path)), loader_(std::move(loader)) {
    marks_ = Annotations::load(annotations_path_, data_.geometry().projections.size());
    const auto& rows = data_.rows();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        angle_.push_back(rows[i].angle_deg);
        u_.push_back(rows[i].tracked() ? rows[i].u_px : kNan);
        v_.push_back(rows[i].tracked() ? rows[i].v_px : kNan);
        tu_.push_back(data_.truth_u(i));
        tv_.push_back(data_.truth_v(i));
    }
    // The plots' angle axis follows the scan (app/plot/axis.h): angles unwrapped along it, axis
    // from the first to the last (a_min_ left, a_max_ right, decreasing for a 90 -> -270 scan),
    // lines broken between rows that are not neighbouring frames.
    const plot::AngleAxis axis = plot::angle_axis(angle_);
    angle_ = axis.unwrapped_deg;
    a_min_ = axis.start_deg;
    a_max_ = axis.end_deg;
    std::vector<int> frames;
    for (const TrackRow& r : rows) frames.push_back(r.index);
    for (bool b : plot::segment_breaks(angle_, std::vector<double>(angle_.size(), 0.0), frames, 90.0)) plot_breaks_.push_back(b);
    compute_ranges();
    rebuild_marker_series();
}

void Workstation::compute_ranges() {
    u_min_ = v_min_ = std::numeric_limits<double>::infinity();
    u_max_ = v_max_ = -std::numeric_limits<double>::infinity();
    minmax_finite(u_, u_min_, u_max_);
    minmax_finite(tu_, u_min_, u_max_);
    minmax_finite(v_, v_min_, v_max_);
    minmax_finite(tv_, v_min_, v_max_);
    const DetectorSpec& det = data_.geometry().detector;
    if (!std::isfinite(u_min_)) u_min_ = 0, u_max_ = det.cols - 1;  // nothing yet: the detector
    if (!std::isfinite(v_min_)) v_min_ = 0, v_max_ = det.rows - 1;
    // A little headroom so markers at the extremes stay visible.
    const double mu = std::max(2.0, 0.08 * (u_max_ - u_min_)), mv = std::max(2.0, 0.08 * (v_max_ - v_min_));
    u_min_ -= mu, u_max_ += mu, v_min_ -= mv, v_max_ += mv;
}

void Workstation::apply_rows(const std::vector<TrackRow>& rows) {
    if (rows.empty()) return;
    for (const TrackRow& r : rows) {
        const std::size_t i = data_.set_row(r);
        if (i >= data_.size()) continue;
        u_[i] = r.tracked() ? r.u_px : kNan;
        v_[i] = r.tracked() ? r.v_px : kNan;
    }
    compute_ranges();
    rebuild_marker_series();
}

std::optional<int> Workstation::take_export_request() {
    auto e = export_;
    export_.reset();
    return e;
}

std::optional<Workstation::RerunRequest> Workstation::take_rerun_request() {
    auto r = rerun_;
    rerun_.reset();
    return r;
}

void Workstation::draw_tracking_controls(ui::Context& ui) {
    if (!tracking_.active) return;
    const ui::Style& st = ui.style();
    ui.layout_row({0});
    ui.layout_space(4);
    ui.label("Tracking (" + (tracking_.where.empty() ? std::string("background") : tracking_.where) + ")", st.text_dim);
    ui.slider("Window scale", rerun_window_scale_, 1.2f, 6.0f, "%.2f");
    ui.tooltip("Matching window side / tumour box side (paper: 2-4)");
    ui.slider_int("Search radius px", rerun_radius_px_, 0, 64);
    ui.tooltip("First search: +- this around the prediction");
    if (ui.button("Re-track from here (R)"))
        rerun_ = RerunRequest{std::size_t(data_.rows()[current_].index), double(rerun_window_scale_), rerun_radius_px_};
    ui.tooltip("Restart the tracker here with these options (full search first)");
    if (!tracking_.error.empty()) ui.label("stopped: " + tracking_.error, palette::kMarkedMiss);
}

void Workstation::rebuild_marker_series() {
    marked_x_.clear(), marked_u_.clear(), marked_v_.clear(), auto_x_.clear(), auto_u_.clear(), auto_v_.clear();
    const auto& rows = data_.rows();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        if (marks_.is_miss(rows[i].index)) {
            marked_x_.push_back(angle_[i]);
            // Untracked projections have no u/v: mark them at the truth or the bottom edge.
            marked_u_.push_back(std::isfinite(u_[i]) ? u_[i] : std::isfinite(tu_[i]) ? tu_[i] : u_min_);
            marked_v_.push_back(std::isfinite(v_[i]) ? v_[i] : std::isfinite(tv_[i]) ? tv_[i] : v_min_);
        }
        if (data_.automatic_miss(i)) {
            auto_x_.push_back(angle_[i]);
            auto_u_.push_back(std::isfinite(tu_[i]) ? tu_[i] : u_min_);
            auto_v_.push_back(std::isfinite(tv_[i]) ? tv_[i] : v_min_);
        }
    }
}

void Workstation::set_current_row(std::size_t row) { current_ = std::min(row, data_.size() - 1); }

std::vector<std::pair<int, const ImageF*>> Workstation::take_image_updates() {
    std::vector<std::pair<int, const ImageF*>> out;
    if (image_dirty_ && !image_.empty()) out.emplace_back(kProjectionTextureId, &image_);
    image_dirty_ = false;
    if (track_images_dirty_ && track_images_) {
        if (!track_images_->drr_window.empty()) out.emplace_back(kDrrWindowTextureId, &track_images_->drr_window);
        if (!track_images_->intensified.empty()) out.emplace_back(kIntensifiedTextureId, &track_images_->intensified);
        if (!track_images_->ncc_first.empty()) out.emplace_back(kNccFirstTextureId, &track_images_->ncc_first);
        if (!track_images_->ncc_second.empty()) out.emplace_back(kNccSecondTextureId, &track_images_->ncc_second);
    }
    track_images_dirty_ = false;
    return out;
}

void Workstation::refresh_track_images() {
    if (!images_lookup_) return;
    auto imgs = images_lookup_(data_.rows()[current_].index);
    if (imgs == track_images_) return;
    track_images_ = std::move(imgs);
    track_images_dirty_ = true;
    if (track_images_) {
        auto_window_level(track_images_->drr_window, drr_level_, drr_window_);
        if (!track_images_->intensified.empty()) auto_window_level(track_images_->intensified, int_level_, int_window_);
        // NCC maps: the heat scale spans each map's own range, so the peak's shape shows.
        auto range = [](const ImageF& m, float& level, float& window) {
            float lo = 1.f, hi = -1.f;
            for (float v : m.px)
                if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
            if (!(hi > lo)) lo = -1.f, hi = 1.f;
            level = 0.5f * (lo + hi), window = hi - lo;
        };
        range(track_images_->ncc_first, ncc1_level_, ncc1_window_);
        range(track_images_->ncc_second, ncc2_level_, ncc2_window_);
        if (!(drr_window_ > 0)) drr_window_ = 1.f;
        if (!(int_window_ > 0)) int_window_ = 1.f;
    }
}

void Workstation::load_current_projection() {
    if (loaded_ == current_) return;
    const auto t0 = std::chrono::steady_clock::now();
    struct AddTime {  // counted however the load ends
        std::chrono::steady_clock::time_point t0;
        double& ms;
        ~AddTime() { ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(); }
    } add_time{t0, load_ms_};
    loaded_ = current_;
    image_error_.clear();
    try {
        image_ = loader_(std::size_t(data_.rows()[current_].index));
        auto_window_level(image_, auto_level_, auto_window_);
        if (!(auto_window_ > 0)) auto_window_ = 1.f;
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (float v : image_.px)
            if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
        image_min_ = std::isfinite(lo) ? lo : 0.f;
        image_max_ = std::isfinite(hi) && hi > lo ? hi : image_min_ + 1.f;
        if (toggles.auto_window) level_ = auto_level_, window_ = auto_window_;
        image_dirty_ = true;
    } catch (const InputError& e) {
        // A bad projection file must not close the workstation: say so where the image would be.
        image_error_ = e.what();
        image_ = ImageF();
    }
}

// ------------------------------------------------------------------ marks

void Workstation::save_marks() {
    try {
        marks_.save(annotations_path_);
        save_error_.clear();
    } catch (const std::exception& e) {
        // Keep the marks in memory and retry at the next change; the old file stays intact.
        save_error_ = e.what();
    }
    rebuild_marker_series();
}

void Workstation::toggle_miss() {
    marks_.toggle_miss(data_.rows()[current_].index);
    note_ = marks_.note(data_.rows()[current_].index);
    save_marks();
}

// ------------------------------------------------------------------ frame

void Workstation::handle_keys(ui::Context& ui, double now_s) {
    const std::size_t n = data_.size(), last = n - 1;
    auto step = [&](long d) {
        const long t = std::clamp(long(current_) + d, 0L, long(last));
        current_ = std::size_t(t);
    };
    if (ui.key_pressed(ui::Key::Right)) step(+1);
    if (ui.key_pressed(ui::Key::Left)) step(-1);
    if (ui.key_pressed(ui::Key::PageDown)) step(+10);
    if (ui.key_pressed(ui::Key::PageUp)) step(-10);
    if (ui.key_pressed(ui::Key::Home)) current_ = 0;
    if (ui.key_pressed(ui::Key::End)) current_ = last;
    if (ui.key_pressed(ui::Key::M)) toggle_miss();
    if (ui.key_pressed(ui::Key::E)) export_ = data_.rows()[current_].index;
    if (ui.key_pressed(ui::Key::R) && tracking_.active)
        rerun_ = RerunRequest{std::size_t(data_.rows()[current_].index), double(rerun_window_scale_), rerun_radius_px_};
    if (ui.key_pressed(ui::Key::Space)) {
        playing_ = !playing_;
        if (playing_ && current_ == last) current_ = 0;
        play_clock_s_ = 0.0;
        last_now_s_ = now_s;  // time before the press does not count as play
    }
    if (playing_) {
        play_clock_s_ += std::max(0.0, now_s - last_now_s_);
        const double dt = data_.frame_interval_s();
        while (play_clock_s_ >= dt && playing_) {
            play_clock_s_ -= dt;
            if (current_ < last) ++current_;
            if (current_ == last) playing_ = false;
        }
    }
    last_now_s_ = now_s;
}

void Workstation::frame(ui::Context& ui, double now_s) {
    const DetectorSpec& det = data_.geometry().detector;
    const WorkstationLayout L = WorkstationLayout::compute(ui.width(), ui.height(), ui.scale(), det.cols, det.rows);
    load_ms_ = 0.0;
    handle_keys(ui, now_s);
    load_current_projection();  // so the panel's window/level shows this projection's values
    // Plots and panel may move the current projection; draw the image afterwards so it matches.
    draw_plots(ui, L);
    draw_panel(ui, L, now_s);
    load_current_projection();
    refresh_track_images();
    draw_image_view(ui, L);
}

void Workstation::draw_image_view(ui::Context& ui, const WorkstationLayout& L) {
    const int s = ui.scale();
    const TrackRow& row = data_.rows()[current_];
    const std::size_t i = current_;
    const bool marked = marks_.is_miss(row.index), automatic = data_.automatic_miss(i);

    // Header line: where we are and what the tracker said.
    ui.draw_rect(L.header, ui.style().panel);
    std::string info = "#" + std::to_string(row.index) + "  angle " + format_double("%.2f", row.angle_deg) + " deg   CC1 " +
                       format_double("%.3f", row.cc_first) + "  CC2 " + format_double("%.3f", row.cc_second) + "   " + row.status;
    if (data_.have_truth()) {
        const double e = data_.error_mm(i);
        info += std::isfinite(e) ? "   error " + format_double("%.2f", e) + " mm" : std::string("   error n/a");
    }
    if (row.pending()) info = "#" + std::to_string(row.index) + "  angle " + format_double("%.2f", row.angle_deg) + " deg   not tracked yet";
    ui.push_clip(L.header);
    ui.draw_text(L.header.x + 8 * s, L.header.y + (L.header.h - ui::line_height_px(s)) / 2, info, ui.style().text);
    if (tracking_.active && (tracking_.running || tracking_.done + tracking_.first < tracking_.total)) {
        // Progress of the background run, right-aligned in the header.
        const std::size_t todo = tracking_.total - tracking_.first;
        const std::string t = "tracking " + std::to_string(tracking_.first + tracking_.done) + "/" +
                              std::to_string(tracking_.total) +
                              (tracking_.seconds_per_projection > 0 ? "  " + format_double("%.2f", tracking_.seconds_per_projection) + " s each" : "");
        const int bw = 160 * s, bh = 10 * s, tw = ui::text_width_px(t, s);
        const int bx = L.header.x + L.header.w - bw - 8 * s, by = L.header.y + (L.header.h - bh) / 2;
        ui.draw_rect(ui::Rect{bx, by, bw, bh}, ui.style().base);
        const int fill = todo ? int(double(bw) * double(tracking_.done) / double(todo)) : bw;
        ui.draw_rect(ui::Rect{bx, by, fill, bh}, ui.style().accent);
        ui.draw_text(bx - tw - 8 * s, L.header.y + (L.header.h - ui::line_height_px(s)) / 2, t, ui.style().text_dim);
    }
    ui.pop_clip();

    ui.push_clip(L.image_area);
    if (!image_.empty()) {
        ui.draw_image(L.image_rect, kProjectionTextureId, level_, window_);
    } else {
        ui.draw_rect(L.image_rect, ui::Color{0, 0, 0, 255});
        if (!image_error_.empty())
            ui.draw_text(L.image_rect.x + 8 * s, L.image_rect.y + 8 * s, "cannot show this projection:\n" + image_error_,
                         palette::kMarkedMiss);
    }
    // The tracker's tumour-free DRR of the matching window, at its found place: blended, or as
    // a checkerboard with the projection (edges that continue across tiles = good registration).
    const bool have_drr = track_images_ && !track_images_->drr_window.empty() && !row.first.empty() && !row.pending();
    if (have_drr && (toggles.drr_blend || toggles.drr_checker)) {
        const ImageF& d = track_images_->drr_window;
        const ui::Rect wr = L.to_screen(RectI{row.first.x, row.first.y, d.width, d.height});
        if (toggles.drr_checker) {
            constexpr int kTiles = 6;
            for (int ty = 0; ty < kTiles; ++ty)
                for (int tx = 0; tx < kTiles; ++tx) {
                    if ((tx + ty) % 2) continue;
                    const int x0 = wr.x + wr.w * tx / kTiles, x1 = wr.x + wr.w * (tx + 1) / kTiles;
                    const int y0 = wr.y + wr.h * ty / kTiles, y1 = wr.y + wr.h * (ty + 1) / kTiles;
                    ui.draw_image(ui::Rect{x0, y0, x1 - x0, y1 - y0}, kDrrWindowTextureId, drr_level_, drr_window_,
                                  ui::Colormap::Grey, 255, float(tx) / kTiles, float(ty) / kTiles, float(tx + 1) / kTiles,
                                  float(ty + 1) / kTiles);
                }
        } else {
            ui.draw_image(wr, kDrrWindowTextureId, drr_level_, drr_window_, ui::Colormap::Grey, 128);
        }
    }
    if (toggles.ncc_first && track_images_ && !track_images_->ncc_first.empty() && !row.pending())
        ui.draw_image(L.to_screen(track_images_->ncc_first_at), kNccFirstTextureId, ncc1_level_, ncc1_window_,
                      ui::Colormap::Heat, 190);
    const int t = 2 * s;
    auto tag = [&](int x, int y, const std::string& text, ui::Color c) {
        const int w = ui::text_width_px(text, s) + 4 * s, h = ui::line_height_px(s);
        ui.draw_rect(ui::Rect{x, y, w, h}, ui::Color{0, 0, 0, 170});
        ui.draw_text(x + 2 * s, y, text, c);
    };
    if (toggles.matching_window && !row.first.empty()) {
        const ui::Rect r = L.to_screen(row.first);
        ui.draw_box(r, palette::kMatchingWindow, t);
        tag(r.x, r.y - ui::line_height_px(s) - s, "matching window", palette::kMatchingWindow);
    }
    if (toggles.tumour_box && !row.second.empty()) {
        const ui::Rect r = L.to_screen(row.second);
        ui.draw_box(r, palette::kTumourBox, t);
        tag(r.x, r.y + r.h + s, "tumour", palette::kTumourBox);
    }
    const int arm = 7 * s;
    if (toggles.truth && data_.have_truth() && std::isfinite(data_.truth_u(i))) {
        int x, y;
        L.point_to_screen(data_.truth_u(i), data_.truth_v(i), x, y);
        ui.draw_line(x - arm, y - arm, x + arm, y + arm, palette::kTruth, s);
        ui.draw_line(x - arm, y + arm, x + arm, y - arm, palette::kTruth, s);
    }
    if (toggles.centroid && row.tracked()) {
        int x, y;
        L.point_to_screen(row.u_px, row.v_px, x, y);
        ui.draw_line(x - arm, y, x + arm, y, palette::kTracked, s);
        ui.draw_line(x, y - arm, x, y + arm, palette::kTracked, s);
    }
    const ui::Rect ir = L.image_rect.intersect(L.image_area);
    int tag_y = ir.y + 4 * s;
    if (marked) {
        ui.draw_box(ir, palette::kMarkedMiss, 3 * s);
        tag(ir.x + 6 * s, tag_y, "MARKED MISS", palette::kMarkedMiss);
        tag_y += ui::line_height_px(s) + 2 * s;
    }
    if (automatic) tag(ir.x + 6 * s, tag_y, "AUTOMATIC MISS (error > " + format_double("%.1f", data_.tolerance_mm()) + " mm)", palette::kAutoMiss);
    // Insets, bottom right: the intensified region the second search ran on, and its NCC map.
    int inset_right = L.image_area.x + L.image_area.w - 8 * s;
    auto inset = [&](const ImageF& q, int texture, float level, float window, ui::Colormap map, const char* title) {
        const int side = 180 * s;
        const double z = std::min(double(side) / q.width, double(side) / q.height);
        const int w = std::max(1, int(q.width * z)), h = std::max(1, int(q.height * z));
        const int tw = std::max(w, ui::text_width_px(title, s));
        const ui::Rect box{inset_right - tw, L.image_area.y + L.image_area.h - h - 8 * s, w, h};
        ui.draw_rect(ui::Rect{box.x - 2 * s, box.y - ui::line_height_px(s) - 2 * s, tw + 4 * s, box.h + ui::line_height_px(s) + 4 * s},
                     ui::Color{0, 0, 0, 200});
        ui.draw_image(box, texture, level, window, map);
        ui.draw_text(box.x, box.y - ui::line_height_px(s) - s, title, ui.style().text);
        inset_right = box.x - 10 * s;
    };
    if (track_images_ && !row.pending()) {
        if (toggles.intensified && !track_images_->intensified.empty())
            inset(track_images_->intensified, kIntensifiedTextureId, int_level_, int_window_, ui::Colormap::Grey,
                  "intensified (2nd search)");
        if (toggles.ncc_second && !track_images_->ncc_second.empty())
            inset(track_images_->ncc_second, kNccSecondTextureId, ncc2_level_, ncc2_window_, ui::Colormap::Heat,
                  "NCC, 2nd search");
    }
    ui.pop_clip();
}

void Workstation::draw_panel(ui::Context& ui, const WorkstationLayout& L, double now_s) {
    const std::size_t n = data_.size();
    const TrackRow& row = data_.rows()[current_];
    const ui::Style& st = ui.style();
    ui.begin_panel(L.panel);
    ui.push_id("panel");

    ui.layout_row({0});
    ui.label("lungtrack QA workstation", st.accent);
    ui.label("Projection " + std::to_string(current_ + 1) + " of " + std::to_string(n) + "  (index " +
             std::to_string(row.index) + ")");
    int r = int(current_);
    if (ui.slider_int("Projection", r, 0, int(n) - 1)) current_ = std::size_t(r);
    ui.tooltip("Drag to scrub; keys <- -> one, PgUp/PgDn ten, Home/End");

    ui.layout_row({0, 0, 0, 0, 0});
    if (ui.button("|<")) current_ = 0;
    ui.tooltip("First projection (Home)");
    if (ui.button("<")) current_ = current_ ? current_ - 1 : 0;
    ui.tooltip("Previous (Left)");
    if (ui.button(playing_ ? "Pause" : "Play")) {
        playing_ = !playing_;
        if (playing_ && current_ + 1 == n) current_ = 0;
        play_clock_s_ = 0;
        last_now_s_ = now_s;
    }
    ui.tooltip("Play at the acquisition's frame rate (Space)");
    if (ui.button(">")) current_ = std::min(n - 1, current_ + 1);
    ui.tooltip("Next (Right)");
    if (ui.button(">|")) current_ = n - 1;
    ui.tooltip("Last projection (End)");

    ui.layout_row({0});
    ui.layout_space(4);
    ui.label("Overlays", st.text_dim);
    // Each overlay's label is written in its own colour: the legend and the switch in one.
    ui.toggle("Matching window (1st search)", toggles.matching_window, palette::kMatchingWindow);
    ui.toggle("Tumour box (2nd search)", toggles.tumour_box, palette::kTumourBox);
    ui.toggle("Tracked centroid (+)", toggles.centroid, palette::kTracked);
    if (data_.have_truth()) ui.toggle("Ground truth (x)", toggles.truth, palette::kTruth);
    if (images_lookup_) {
        if (ui.toggle("DRR blend (matching window)", toggles.drr_blend) && toggles.drr_blend) toggles.drr_checker = false;
        ui.tooltip("The tracker's tumour-free DRR at the found place, half transparent");
        if (ui.toggle("DRR checkerboard", toggles.drr_checker) && toggles.drr_checker) toggles.drr_blend = false;
        ui.tooltip("DRR and projection in alternate tiles: anatomy continuing across tiles = good match");
        ui.toggle("Intensified image (inset)", toggles.intensified);
        ui.tooltip("The histogram-equalised, subtracted region the second search ran on");
        ui.toggle("NCC map, 1st search (heat)", toggles.ncc_first);
        ui.tooltip("NCC of the DRR window around the found place (its centre per pixel)");
        ui.toggle("NCC map, 2nd search (inset)", toggles.ncc_second);
        ui.tooltip("NCC of the tumour template over the intensified region");
    }
    if (ui.toggle("Auto window/level", toggles.auto_window) && toggles.auto_window) level_ = auto_level_, window_ = auto_window_;
    const float range = std::max(1e-6f, image_max_ - image_min_);
    if (ui.slider("Level", level_, image_min_, image_max_, "%.3f")) toggles.auto_window = false;
    if (ui.slider("Window", window_, range * 1e-3f, 2.f * range, "%.3f")) toggles.auto_window = false;

    ui.layout_space(4);
    ui.label("Misses", st.text_dim);
    const bool marked = marks_.is_miss(row.index);
    if (ui.button(marked ? "Unmark miss (M)" : "Mark miss (M)")) toggle_miss();
    ui.tooltip("Toggle 'miss' on this projection; saved at once to annotations.json");
    if (note_row_ != current_) {
        note_ = marks_.note(row.index);
        note_row_ = current_;
    }
    ui.layout_row({44, 0});
    ui.label("Note");
    if (ui.text_field("note", note_, 200) & ui::kChanged) {
        marks_.set_note(row.index, note_);  // a note explains a miss: it marks one
        save_marks();
    }
    ui.tooltip("Optional note for this miss (typing marks the projection)");

    const MissCounts c = data_.counts(marks_);
    ui.layout_row({0});
    ui.layout_space(2);
    ui.label("Success rate " + format_double("%.1f", 100.0 * c.success_rate()) + "%  (" + std::to_string(c.projections - c.marked) +
                 "/" + std::to_string(c.projections) + ")",
             ui::Color{255, 255, 255, 255});
    ui.label("Marked misses: " + std::to_string(c.marked), palette::kMarkedMiss);
    if (c.have_truth) {
        ui.label("Automatic (>" + format_double("%.1f", data_.tolerance_mm()) + " mm): " + std::to_string(c.automatic) + " -> " +
                     format_double("%.1f", 100.0 * c.automatic_success_rate()) + "%",
                 palette::kAutoMiss);
        ui.label("Marked vs automatic disagree: " + std::to_string(c.disagree));
    }
    ui.layout_row({0, 0});
    auto jump = [&](int dir) {
        for (long k = long(current_) + dir; k >= 0 && k < long(n); k += dir)
            if (marks_.is_miss(data_.rows()[std::size_t(k)].index) || data_.automatic_miss(std::size_t(k))) {
                current_ = std::size_t(k);
                return;
            }
    };
    if (ui.button("< Prev miss")) jump(-1);
    if (ui.button("Next miss >")) jump(+1);
    ui.layout_row({0});
    if (ui.button("Export this projection (E)")) export_ = row.index;
    ui.tooltip("Screenshot PNG and float images (.exr) of this projection into the results' export/ folder");
    if (!export_note_.empty()) ui.label(export_note_, st.text_dim);
    if (!save_error_.empty()) ui.label("NOT SAVED: " + save_error_, palette::kMarkedMiss);
    else ui.label("Marks saved to annotations.json", st.text_dim);

    draw_tracking_controls(ui);
    ui.layout_row({0});
    ui.layout_space(6);
    ui.label("Keys: <- -> step  PgUp/PgDn 10", st.text_dim);
    ui.label("Home/End  Space play  M miss", st.text_dim);
    if (!status_line_.empty()) ui.label(status_line_, st.text_dim);
    ui.label("UI " + format_double("%.2f", ui_ms_) + " ms  GL draw " + format_double("%.2f", draw_ms_) + " ms (median)", st.text_dim);
    ui.pop_id();
    ui.end_panel();
}

void Workstation::draw_plots(ui::Context& ui, const WorkstationLayout& L) {
    const int s = ui.scale();
    ui.begin_panel(L.plot_area);
    const int h = (L.plot_area.h - 3 * ui.style().padding * s) / (2 * s);
    const double cursor = angle_[current_];
    const std::size_t n = angle_.size();
    auto spec = [&](const char* title, const std::vector<double>& y, const std::vector<double>& ty,
                    const std::vector<double>& my, const std::vector<double>& ay, double lo, double hi) {
        ui::PlotSpec p;
        p.x_min = a_min_, p.x_max = a_max_, p.y_min = lo, p.y_max = hi;
        p.title = title;
        p.x_label = "gantry angle (deg)";
        p.cursor_x = cursor;
        p.series.push_back(ui::PlotSeries{angle_.data(), y.data(), n, ui::Color{120, 180, 255, 255}, false, 3, plot_breaks_.data()});
        if (data_.have_truth())
            p.series.push_back(ui::PlotSeries{angle_.data(), ty.data(), n, palette::kTruth, false, 3, plot_breaks_.data()});
        p.series.push_back(ui::PlotSeries{auto_x_.data(), ay.data(), auto_x_.size(), palette::kAutoMiss, true, 5});
        p.series.push_back(ui::PlotSeries{marked_x_.data(), my.data(), marked_x_.size(), palette::kMarkedMiss, true, 7});
        return p;
    };
    const std::string u_title = data_.have_truth() ? "u (px): tracked (blue), truth (green)" : "u (px): tracked (blue)";
    // The legend names only what is drawn.
    const std::string v_title = "v (px)" + std::string(!marked_x_.empty() || !auto_x_.empty() ? ": " : "") +
                                (marked_x_.empty() ? "" : "marked misses (red)") +
                                (!marked_x_.empty() && !auto_x_.empty() ? ", " : "") + (auto_x_.empty() ? "" : "automatic (orange)");
    if (auto x = ui.plot("plot_u", spec(u_title.c_str(), u_, tu_, marked_u_, auto_u_, u_min_, u_max_), h))
        current_ = plot::nearest_index(angle_, *x);
    if (auto x = ui.plot("plot_v", spec(v_title.c_str(), v_, tv_, marked_v_, auto_v_, v_min_, v_max_), h))
        current_ = plot::nearest_index(angle_, *x);
    ui.end_panel();
}

}  // namespace lt
