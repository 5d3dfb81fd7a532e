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

namespace lt {

namespace {
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

void minmax_finite(const std::vector<double>& a, double& lo, double& hi) {
    for (double v : a)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
}
}  // namespace

// ------------------------------------------------------------------ set-up

Workstation::Workstation(SeriesData data, std::string annotations_path, ProjectionLoader loader)
    : data_(std::move(data)), annotations_path_(std::move(annotations_path)), loader_(std::move(loader)) {
    marks_ = Annotations::load(annotations_path_, data_.geometry().projections.size());
    const auto& rows = data_.rows();
    PlotSeriesSet& p = plots_;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        p.angle.push_back(rows[i].angle_deg);
        p.u.push_back(rows[i].tracked() ? rows[i].u_px : kNan);
        p.v.push_back(rows[i].tracked() ? rows[i].v_px : kNan);
        p.tu.push_back(data_.truth_u(i));
        p.tv.push_back(data_.truth_v(i));
    }
    // The plots' angle axis follows the scan (app/plot/axis.h): angles unwrapped along it, axis
    // from the first to the last (decreasing for a 90 -> -270 scan), lines broken between rows
    // that are not neighbouring frames.
    const plot::AngleAxis axis = plot::angle_axis(p.angle);
    p.angle = axis.unwrapped_deg;
    p.a_min = axis.start_deg;
    p.a_max = axis.end_deg;
    std::vector<int> frames;
    for (const TrackRow& r : rows) frames.push_back(r.index);
    for (bool b : plot::segment_breaks(p.angle, std::vector<double>(p.angle.size(), 0.0), frames, 90.0)) p.breaks.push_back(b);
    compute_ranges();
    rebuild_marker_series();
}

void Workstation::compute_ranges() {
    PlotSeriesSet& p = plots_;
    p.u_min = p.v_min = std::numeric_limits<double>::infinity();
    p.u_max = p.v_max = -std::numeric_limits<double>::infinity();
    minmax_finite(p.u, p.u_min, p.u_max);
    minmax_finite(p.tu, p.u_min, p.u_max);
    minmax_finite(p.v, p.v_min, p.v_max);
    minmax_finite(p.tv, p.v_min, p.v_max);
    const DetectorSpec& det = data_.geometry().detector;
    if (!std::isfinite(p.u_min)) p.u_min = 0, p.u_max = det.cols - 1;  // nothing yet: the detector
    if (!std::isfinite(p.v_min)) p.v_min = 0, p.v_max = det.rows - 1;
    // A little headroom so markers at the extremes stay visible.
    const double mu = std::max(2.0, 0.08 * (p.u_max - p.u_min)), mv = std::max(2.0, 0.08 * (p.v_max - p.v_min));
    p.u_min -= mu, p.u_max += mu, p.v_min -= mv, p.v_max += mv;
}

void Workstation::apply_rows(const std::vector<TrackRow>& rows) {
    if (rows.empty()) return;
    for (const TrackRow& r : rows) {
        const std::size_t i = data_.set_row(r);
        if (i >= data_.size()) continue;
        plots_.u[i] = r.tracked() ? r.u_px : kNan;
        plots_.v[i] = r.tracked() ? r.v_px : kNan;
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

void Workstation::rebuild_marker_series() {
    PlotSeriesSet& p = plots_;
    p.marked_x.clear(), p.marked_u.clear(), p.marked_v.clear(), p.auto_x.clear(), p.auto_u.clear(), p.auto_v.clear();
    const auto& rows = data_.rows();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        if (marks_.is_miss(rows[i].index)) {
            p.marked_x.push_back(p.angle[i]);
            // Untracked projections have no u/v: mark them at the truth or the bottom edge.
            p.marked_u.push_back(std::isfinite(p.u[i]) ? p.u[i] : std::isfinite(p.tu[i]) ? p.tu[i] : p.u_min);
            p.marked_v.push_back(std::isfinite(p.v[i]) ? p.v[i] : std::isfinite(p.tv[i]) ? p.tv[i] : p.v_min);
        }
        if (data_.automatic_miss(i)) {
            p.auto_x.push_back(p.angle[i]);
            p.auto_u.push_back(std::isfinite(p.tu[i]) ? p.tu[i] : p.u_min);
            p.auto_v.push_back(std::isfinite(p.tv[i]) ? p.tv[i] : p.v_min);
        }
    }
}

void Workstation::set_current_row(std::size_t row) { current_ = std::min(row, data_.size() - 1); }

std::vector<std::pair<int, const ImageF*>> Workstation::take_image_updates() {
    std::vector<std::pair<int, const ImageF*>> out;
    if (shown_.dirty && !shown_.image.empty()) out.emplace_back(kProjectionTextureId, &shown_.image);
    shown_.dirty = false;
    if (track_.dirty && track_.images) {
        if (!track_.images->drr_window.empty()) out.emplace_back(kDrrWindowTextureId, &track_.images->drr_window);
        if (!track_.images->intensified.empty()) out.emplace_back(kIntensifiedTextureId, &track_.images->intensified);
        if (!track_.images->ncc_first.empty()) out.emplace_back(kNccFirstTextureId, &track_.images->ncc_first);
        if (!track_.images->ncc_second.empty()) out.emplace_back(kNccSecondTextureId, &track_.images->ncc_second);
    }
    track_.dirty = false;
    return out;
}

void Workstation::refresh_track_images() {
    if (!images_lookup_) return;
    auto imgs = images_lookup_(data_.rows()[current_].index);
    if (imgs == track_.images) return;
    track_.images = std::move(imgs);
    track_.dirty = true;
    if (!track_.images) return;
    track_.fits.drr = fit_window_level(track_.images->drr_window);
    if (!track_.images->intensified.empty()) track_.fits.intensified = fit_window_level(track_.images->intensified);
    track_.fits.ncc_first = fit_ncc_range(track_.images->ncc_first);
    track_.fits.ncc_second = fit_ncc_range(track_.images->ncc_second);
}

void Workstation::load_current_projection() {
    if (shown_.row == current_) return;
    const auto t0 = std::chrono::steady_clock::now();
    struct AddTime {  // counted however the load ends
        std::chrono::steady_clock::time_point t0;
        double& ms;
        ~AddTime() { ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(); }
    } add_time{t0, times_.load_ms};
    shown_.row = current_;
    shown_.error.clear();
    try {
        shown_.image = loader_(std::size_t(data_.rows()[current_].index));
        shown_.display.fit_to(shown_.image);
        if (toggles.auto_window) shown_.display.shown = shown_.display.fit;
        shown_.dirty = true;
    } catch (const InputError& e) {
        // A bad projection file must not close the workstation: say so where the image would be.
        shown_.error = e.what();
        shown_.image = ImageF();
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

void Workstation::jump_to_miss(int dir, bool unsure) {
    const long n = long(data_.size());
    for (long k = long(current_) + dir; k >= 0 && k < n; k += dir)
        if (const TrackRow& r = data_.rows()[std::size_t(k)];
            unsure ? r.untrusted() : marks_.is_miss(r.index) || data_.automatic_miss(std::size_t(k))) {
            current_ = std::size_t(k);
            return;
        }
}

// ------------------------------------------------------------------ actions

void Workstation::apply(const Action& a, double now_s) {
    const std::size_t last = data_.size() - 1;
    const int index = data_.rows()[current_].index;
    switch (a.kind) {
    case Action::Kind::Step: current_ = std::size_t(std::clamp(long(current_) + a.amount, 0L, long(last))); break;
    case Action::Kind::First: current_ = 0; break;
    case Action::Kind::Last: current_ = last; break;
    case Action::Kind::Select: set_current_row(std::size_t(std::max(0L, a.amount))); break;
    case Action::Kind::TogglePlay: playback_.toggle(now_s, current_, last); break;
    case Action::Kind::ToggleMiss: toggle_miss(); break;
    case Action::Kind::PrevMiss: jump_to_miss(-1); break;
    case Action::Kind::NextMiss: jump_to_miss(+1); break;
    case Action::Kind::PrevUnsure: jump_to_miss(-1, true); break;
    case Action::Kind::NextUnsure: jump_to_miss(+1, true); break;
    case Action::Kind::Export: export_ = index; break;
    case Action::Kind::Rerun:
        if (tracking_.active)  // only a view with a tracker can re-run
            rerun_ = RerunRequest{std::size_t(index), double(rerun_settings_.window_scale), rerun_settings_.search_radius_px};
        break;
    }
}

// ------------------------------------------------------------------ frame

void Workstation::handle_keys(ui::Context& ui, double now_s) {
    for (const Shortcut& k : workstation_shortcuts())
        if (ui.key_pressed(k.key)) apply(k.action, now_s);
    playback_.tick(now_s, data_.frame_interval_s(), current_, data_.size() - 1);
}

void Workstation::frame(ui::Context& ui, double now_s) {
    const DetectorSpec& det = data_.geometry().detector;
    const WorkstationLayout L = WorkstationLayout::compute(ui.width(), ui.height(), ui.scale(), det.cols, det.rows);
    times_.load_ms = 0.0;
    handle_keys(ui, now_s);
    load_current_projection();  // so the panel's window/level shows this projection's values
    // Plots and panel may move the current projection; draw the image afterwards so it matches.
    draw_plots(ui, L);
    draw_panel(ui, L, now_s);
    load_current_projection();
    refresh_track_images();
    draw_header(ui, L);
    draw_image_view(ui, L);
}

// Where we are and what the tracker said; the background run's progress on the right.
void Workstation::draw_header(ui::Context& ui, const WorkstationLayout& L) {
    const int s = ui.scale();
    const TrackRow& row = data_.rows()[current_];
    ui.draw_rect(L.header, ui.style().panel);
    std::string info = "#" + std::to_string(row.index) + "  angle " + format_double("%.2f", row.angle_deg) + " deg   CC1 " +
                       format_double("%.3f", row.cc_first) + "  CC2 " + format_double("%.3f", row.cc_second) + "   " + row.status;
    if (data_.have_truth()) {
        const double e = data_.error_mm(current_);
        info += std::isfinite(e) ? "   error " + format_double("%.2f", e) + " mm" : std::string("   error n/a");
    }
    if (row.pending()) info = "#" + std::to_string(row.index) + "  angle " + format_double("%.2f", row.angle_deg) + " deg   not tracked yet";
    ui.push_clip(L.header);
    const int text_y = L.header.y + (L.header.h - ui::line_height_px(s)) / 2;
    ui.draw_text(L.header.x + 8 * s, text_y, info, ui.style().text);
    const TrackingStatus& t = tracking_;
    if (t.active && (t.running || t.done + t.skipped + t.first < t.total)) {
        const std::size_t todo = t.total - t.first;
        const std::string text = "tracking " + std::to_string(t.first + t.done + t.skipped) + "/" + std::to_string(t.total) +
                                 (t.skipped ? "  " + std::to_string(t.skipped) + " skipped" : "") +
                                 (t.seconds_per_projection > 0 ? "  " + format_double("%.2f", t.seconds_per_projection) + " s each" : "");
        const int bw = 160 * s, bh = 10 * s, tw = ui::text_width_px(text, s);
        const int bx = L.header.x + L.header.w - bw - 8 * s, by = L.header.y + (L.header.h - bh) / 2;
        ui.draw_rect(ui::Rect{bx, by, bw, bh}, ui.style().base);
        const int fill = todo ? int(double(bw) * double(t.done + t.skipped) / double(todo)) : bw;
        ui.draw_rect(ui::Rect{bx, by, fill, bh}, ui.style().accent);
        ui.draw_text(bx - tw - 8 * s, text_y, text, ui.style().text_dim);
    }
    ui.pop_clip();
}

void Workstation::draw_image_view(ui::Context& ui, const WorkstationLayout& L) {
    const int s = ui.scale();
    ui.push_clip(L.image_area);
    if (!shown_.image.empty()) {
        ui.draw_image(L.image_rect, kProjectionTextureId, shown_.display.shown.level, shown_.display.shown.window);
    } else {
        ui.draw_rect(L.image_rect, ui::Color{0, 0, 0, 255});
        if (!shown_.error.empty())
            ui.draw_text(L.image_rect.x + 8 * s, L.image_rect.y + 8 * s, "cannot show this projection:\n" + shown_.error,
                         palette::kMarkedMiss);
    }
    const TrackRow& row = data_.rows()[current_];
    OverlayScene scene{row, data_.truth_u(current_), data_.truth_v(current_), data_.have_truth(),
                       marks_.is_miss(row.index), data_.automatic_miss(current_), data_.tolerance_mm(),
                       track_.images.get(), track_.fits};
    draw_overlays(ui, L, scene, toggles);
    ui.pop_clip();
}

// ------------------------------------------------------------------ panel

void Workstation::draw_navigation(ui::Context& ui, double now_s) {
    using K = Action::Kind;
    const std::size_t n = data_.size();
    const ui::Style& st = ui.style();
    ui.layout_row({0});
    ui.label("lungtrack QA workstation", st.accent);
    ui.label("Projection " + std::to_string(current_ + 1) + " of " + std::to_string(n) + "  (index " +
             std::to_string(data_.rows()[current_].index) + ")");
    int r = int(current_);
    if (ui.slider_int("Projection", r, 0, int(n) - 1)) apply({K::Select, r}, now_s);
    ui.tooltip("Drag to scrub; keys <- -> one, PgUp/PgDn ten, Home/End");

    ui.layout_row({0, 0, 0, 0, 0});
    const struct {
        const char* label;
        Action action;
        const char* tip;
    } buttons[] = {{"|<", {K::First, 0}, "First projection (Home)"},
                   {"<", {K::Step, -1}, "Previous (Left)"},
                   {playback_.playing() ? "Pause" : "Play", {K::TogglePlay, 0}, "Play at the acquisition's frame rate (Space)"},
                   {">", {K::Step, +1}, "Next (Right)"},
                   {">|", {K::Last, 0}, "Last projection (End)"}};
    for (const auto& b : buttons) {
        if (ui.button(b.label)) apply(b.action, now_s);
        ui.tooltip(b.tip);
    }
}

void Workstation::draw_overlay_switches(ui::Context& ui) {
    ui.layout_row({0});
    ui.layout_space(4);
    ui.label("Overlays", ui.style().text_dim);
    // Each overlay's label is written in its own colour: the legend and the switch in one.
    ui.toggle("Matching window (1st search)", toggles.matching_window, palette::kMatchingWindow);
    ui.toggle("Tumour box (2nd search)", toggles.tumor_box, palette::kTumorBox);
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
    if (ui.toggle("Auto window/level", toggles.auto_window) && toggles.auto_window) shown_.display.shown = shown_.display.fit;
    const float range = std::max(1e-6f, shown_.display.max - shown_.display.min);
    if (ui.slider("Level", shown_.display.shown.level, shown_.display.min, shown_.display.max, "%.3f")) toggles.auto_window = false;
    if (ui.slider("Window", shown_.display.shown.window, range * 1e-3f, 2.f * range, "%.3f")) toggles.auto_window = false;
}

void Workstation::draw_misses(ui::Context& ui) {
    const ui::Style& st = ui.style();
    const TrackRow& row = data_.rows()[current_];
    ui.layout_space(4);
    ui.label("Misses", st.text_dim);
    if (ui.button(marks_.is_miss(row.index) ? "Unmark miss (M)" : "Mark miss (M)")) apply({Action::Kind::ToggleMiss, 0}, 0.0);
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
    if (ui.button("< Prev miss")) apply({Action::Kind::PrevMiss, 0}, 0.0);
    if (ui.button("Next miss >")) apply({Action::Kind::NextMiss, 0}, 0.0);
    // Where the tracker itself says it was not sure (weak, lost): how many, and a way there.
    ui.layout_row({0});
    ui.label("Tracker unsure (weak/lost): " + std::to_string(c.untrusted), palette::kAutoMiss);
    ui.layout_row({0, 0});
    if (ui.button("< Prev unsure")) apply({Action::Kind::PrevUnsure, 0}, 0.0);
    if (ui.button("Next unsure >")) apply({Action::Kind::NextUnsure, 0}, 0.0);
    ui.layout_row({0});
    if (ui.button("Export this projection (E)")) apply({Action::Kind::Export, 0}, 0.0);
    ui.tooltip("Screenshot PNG and float images (.exr) of this projection into the results' export/ folder");
    if (!export_note_.empty()) ui.label(export_note_, st.text_dim);
    if (!save_error_.empty()) ui.label("NOT SAVED: " + save_error_, palette::kMarkedMiss);
    else ui.label("Marks saved to annotations.json", st.text_dim);
}

void Workstation::draw_tracking_controls(ui::Context& ui, double now_s) {
    if (!tracking_.active) return;
    const ui::Style& st = ui.style();
    ui.layout_row({0});
    ui.layout_space(4);
    ui.label("Tracking (" + (tracking_.where.empty() ? std::string("background") : tracking_.where) + ")", st.text_dim);
    ui.slider("Window scale", rerun_settings_.window_scale, 1.2f, 6.0f, "%.2f");
    ui.tooltip("Matching window side / tumour box side (paper: 2-4)");
    ui.slider_int("Search radius px", rerun_settings_.search_radius_px, 0, 64);
    ui.tooltip("First search: +- this around the prediction");
    if (ui.button("Re-track from here (R)")) apply({Action::Kind::Rerun, 0}, now_s);
    ui.tooltip("Restart the tracker here with these options (full search first)");
    if (!tracking_.error.empty()) ui.label("stopped: " + tracking_.error, palette::kMarkedMiss);
}

void Workstation::draw_panel(ui::Context& ui, const WorkstationLayout& L, double now_s) {
    const ui::Style& st = ui.style();
    ui.begin_panel(L.panel);
    ui.push_id("panel");
    draw_navigation(ui, now_s);
    draw_overlay_switches(ui);
    draw_misses(ui);
    draw_tracking_controls(ui, now_s);
    for (const PanelSection& section : sections_) {
        ui.layout_row({0});
        ui.layout_space(4);
        section(ui, data_, current_);
    }
    ui.layout_row({0});
    ui.layout_space(6);
    ui.label("Keys: <- -> step  PgUp/PgDn 10", st.text_dim);
    ui.label("Home/End  Space play  M miss", st.text_dim);
    if (!status_line_.empty()) ui.label(status_line_, st.text_dim);
    ui.label("UI " + format_double("%.2f", times_.ui_ms) + " ms  GL draw " + format_double("%.2f", times_.draw_ms) + " ms (median)",
             st.text_dim);
    ui.pop_id();
    ui.end_panel();
}

// ------------------------------------------------------------------ plots

void Workstation::draw_plots(ui::Context& ui, const WorkstationLayout& L) {
    const int s = ui.scale();
    const PlotSeriesSet& P = plots_;
    ui.begin_panel(L.plot_area);
    const int h = (L.plot_area.h - 3 * ui.style().padding * s) / (2 * s);
    const std::size_t n = P.angle.size();
    auto spec = [&](const char* title, const std::vector<double>& y, const std::vector<double>& ty,
                    const std::vector<double>& my, const std::vector<double>& ay, double lo, double hi) {
        ui::PlotSpec p;
        p.x_min = P.a_min, p.x_max = P.a_max, p.y_min = lo, p.y_max = hi;
        p.title = title;
        p.x_label = "gantry angle (deg)";
        p.cursor_x = P.angle[current_];
        p.series.push_back(ui::PlotSeries{P.angle.data(), y.data(), n, ui::Color{120, 180, 255, 255}, false, 3, P.breaks.data()});
        if (data_.have_truth())
            p.series.push_back(ui::PlotSeries{P.angle.data(), ty.data(), n, palette::kTruth, false, 3, P.breaks.data()});
        p.series.push_back(ui::PlotSeries{P.auto_x.data(), ay.data(), P.auto_x.size(), palette::kAutoMiss, true, 5});
        p.series.push_back(ui::PlotSeries{P.marked_x.data(), my.data(), P.marked_x.size(), palette::kMarkedMiss, true, 7});
        return p;
    };
    const std::string u_title = data_.have_truth() ? "u (px): tracked (blue), truth (green)" : "u (px): tracked (blue)";
    // The legend names only what is drawn.
    const std::string v_title = "v (px)" + std::string(!P.marked_x.empty() || !P.auto_x.empty() ? ": " : "") +
                                (P.marked_x.empty() ? "" : "marked misses (red)") +
                                (!P.marked_x.empty() && !P.auto_x.empty() ? ", " : "") + (P.auto_x.empty() ? "" : "automatic (orange)");
    const double no_time = 0.0;  // a plot click only selects: playback time is not involved
    if (auto x = ui.plot("plot_u", spec(u_title.c_str(), P.u, P.tu, P.marked_u, P.auto_u, P.u_min, P.u_max), h))
        apply({Action::Kind::Select, long(plot::nearest_index(P.angle, *x))}, no_time);
    if (auto x = ui.plot("plot_v", spec(v_title.c_str(), P.v, P.tv, P.marked_v, P.auto_v, P.v_min, P.v_max), h))
        apply({Action::Kind::Select, long(plot::nearest_index(P.angle, *x))}, no_time);
    ui.end_panel();
}

}  // namespace lt
