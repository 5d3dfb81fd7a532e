#include "app/view_session.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/track_csv.h"
#include "app/ui/font.h"
#include "app/ui/rgba_image.h"
#include "app/ui_gl/gl_backend.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"
#include "io/projection_io.h"

namespace lt {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    const std::size_t k = std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

void save_screenshot(const std::string& path, int w, int h) {
    ui::RgbaImage img;
    img.width = w;
    img.height = h;
    img.px = read_framebuffer_rgba8(w, h);
    for (std::size_t i = 3; i < img.px.size(); i += 4) img.px[i] = 255;  // the window is opaque
    write_png_rgba8(path, img, {{"Software", std::string("lungtrack ") + LT_VERSION}});
}

constexpr double kScriptFrameS = 1.0 / 60.0;  // scripted runs use a virtual clock: reproducible playback

}  // namespace

ViewSession::ViewSession(Workstation& ws, ViewSessionOptions opts)
    : ws_(ws), opts_(std::move(opts)), csv_path_(opts_.results + "/track.csv"), win_(opts_.window) {
    // The window's context must be GL 4.5 core (GlError otherwise): the compute passes share it.
    gl_ = GlContext::adopt_current("glfw");
    std::printf("view: %s\n", gl_->describe().c_str());
    if (opts_.scene) {
        tracker_ = std::make_unique<BackgroundTracker>(*opts_.scene, *opts_.geometry,
                                                       opts_.tracker_on_gl ? gl_.get() : nullptr,
                                                       opts_.tracker_gl_required);
        tracker_->set_follow(opts_.follow);
        ws_.set_images_lookup([t = tracker_.get()](int index) { return t->images(index); });
        if (opts_.track_at_start) tracker_->start(0, opts_.tracker);
        was_running_ = opts_.track_at_start;
    }
    backend_ = std::make_unique<UiGlBackend>(ui::make_font_atlas());
}

ViewSession::~ViewSession() = default;

// track.csv as `track` writes it when this view tracked every projection (truth columns too,
// when the truth matches the geometry); else the columns the view knows.
void ViewSession::write_track_csv() {
    std::vector<TrackResult> all;
    if (tracker_->all_results(all))
        write_text_atomically(csv_path_, track_csv(all, opts_.truth, *opts_.geometry));
    else
        write_track_csv_minimal(csv_path_, ws_.data().rows());
}

void ViewSession::pump_tracker() {
    BackgroundTracker& t = *tracker_;
    t.step(0.025);  // GL mode: compute passes in this context, then the UI below
    ws_.apply_rows(t.take_new_rows());
    const bool running = t.running();
    if (was_running_ && !running) {
        ws_.apply_rows(t.take_new_rows());  // the last rows, taken after the thread ended
        if (t.error().empty()) {
            write_track_csv();
            std::printf("view: tracked %zu projections (from %zu); results in %s\n", t.done(), t.first(), csv_path_.c_str());
            for (const SkippedFrame& k : t.skipped())
                std::printf("view: frame %zu skipped, a later one came and it did not read (%s)\n", k.index,
                            printable(k.reason).c_str());
        } else {
            std::fprintf(stderr, "view: tracking stopped: %s\n", printable(t.error()).c_str());
        }
    }
    was_running_ = running;
    Workstation::TrackingStatus st;
    st.active = true;
    st.running = running;
    st.done = t.done();
    st.total = t.total();
    st.first = t.first();
    st.skipped = t.skipped().size();
    st.seconds_per_projection = t.seconds_per_projection();
    st.error = t.error();
    st.where = t.on_gl() ? "GL, this window's context" : "CPU, background thread";
    ws_.set_tracking_status(st);
}

// The frame as shown, and the float images behind it (as the tracker computed them).
void ViewSession::export_projection(int index, int fbw, int fbh) {
    const std::string dir = opts_.results + "/export";
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    char number[16];  // only the number goes through a fixed buffer: paths have no length limit
    std::snprintf(number, sizeof number, "%04d", index);
    const std::string stem = dir + "/" + number;
    try {
        save_screenshot(stem + "_view.png", fbw, fbh);
        int n = 1;
        if (!ws_.current_projection().empty()) write_exr(stem + "_projection.exr", ws_.current_projection()), ++n;
        if (const auto& t = ws_.current_track_images()) {
            const std::pair<const char*, const ImageF*> parts[] = {{"_drr_window.exr", &t->drr_window},
                                                                   {"_intensified.exr", &t->intensified},
                                                                   {"_ncc_first.exr", &t->ncc_first},
                                                                   {"_ncc_second.exr", &t->ncc_second}};
            for (const auto& [suffix, img] : parts)
                if (!img->empty()) write_exr(stem + suffix, *img), ++n;
        }
        ws_.set_export_note("exported " + std::to_string(n) + " files for #" + std::to_string(index));
        std::printf("view: exported %d files to %s_*\n", n, stem.c_str());
    } catch (const std::exception& e) {
        ws_.set_export_note(std::string("export failed: ") + e.what());
    }
}

void ViewSession::rerun(const Workstation::RerunRequest& rr) {
    TrackerOptions o = opts_.tracker;
    o.window_scale = rr.window_scale;
    o.search_radius_px = rr.search_radius_px;
    tracker_->stop();
    std::vector<TrackRow> redo;  // shown as pending until the new results arrive
    for (const TrackRow& r : pending_rows(*opts_.geometry))
        if (std::size_t(r.index) >= rr.first_index) redo.push_back(r);
    ws_.apply_rows(tracker_->take_new_rows());
    ws_.apply_rows(redo);
    tracker_->start(rr.first_index, o);
    was_running_ = true;
    std::printf("view: re-tracking from projection %zu (window scale %.2f, search radius %d px)\n", rr.first_index,
                o.window_scale, o.search_radius_px);
}

bool ViewSession::frame() {
    ScriptPlayer* script = opts_.script.get();
    win_.poll(script ? nullptr : &ui_);  // a script owns the input
    if (tracker_) pump_tracker();
    ScriptPlayer::FrameActions act;
    if (script) act = script->feed(ui_, win_.pixel_ratio(), tracker_ && (tracker_->running() || was_running_));
    const int fbw = win_.framebuffer_width(), fbh = win_.framebuffer_height();
    ui_.set_scale(opts_.forced_ui_scale > 0 ? opts_.forced_ui_scale : win_.ui_scale());

    const auto t0 = std::chrono::steady_clock::now();
    ui_.begin_frame(fbw, fbh);
    ws_.frame(ui_, script ? double(frame_no_) * kScriptFrameS : Window::time_s());
    ui_.end_frame();
    // UI time without the file loading that a scrub triggers (reported apart).
    stats_.build_ms.push_back(std::max(0.0, ms_since(t0) - ws_.last_frame_load_ms()));
    if (ws_.last_frame_load_ms() > 0) stats_.load_ms.push_back(ws_.last_frame_load_ms());

    for (const auto& [id, img] : ws_.take_image_updates()) backend_->upload_image(id, *img);
    const auto t1 = std::chrono::steady_clock::now();
    backend_->draw(ui_.commands(), fbw, fbh);
    glFinish();  // so the draw time includes the GPU (llvmpipe: the CPU) work
    stats_.draw_ms.push_back(ms_since(t1));
    if (stats_.build_ms.size() > 1)
        ws_.set_frame_times(percentile(stats_.build_ms, 0.5), percentile(stats_.draw_ms, 0.5));
    if (ui_.commands().overflowed) std::fprintf(stderr, "view: UI command list full; frame %ld incomplete\n", frame_no_);

    if (!act.screenshot.empty()) save_screenshot(act.screenshot, fbw, fbh);
    if (auto idx = ws_.take_export_request()) export_projection(*idx, fbw, fbh);
    const bool final_shot = !opts_.screenshot_path.empty() && (act.quit || (!script && frame_no_ == 2));
    if (final_shot) save_screenshot(opts_.screenshot_path, fbw, fbh);
    win_.swap();
    ++frame_no_;
    if (act.quit || final_shot) return true;
    if (auto rr = ws_.take_rerun_request(); rr && tracker_) rerun(*rr);
    return false;
}

void ViewSession::print_stats() const {
    const FrameStats& s = stats_;
    std::printf("view: %ld frames at %dx%d (scale %d); UI build median %.3f ms (p95 %.3f), GL draw median %.3f ms (p95 %.3f), "
                "projection load median %.1f ms (%zu loads)\n",
                frame_no_, win_.framebuffer_width(), win_.framebuffer_height(), ui_.scale(), percentile(s.build_ms, 0.5),
                percentile(s.build_ms, 0.95), percentile(s.draw_ms, 0.5), percentile(s.draw_ms, 0.95),
                percentile(s.load_ms, 0.5), s.load_ms.size());
}

void ViewSession::run() {
    while (!win_.should_close())
        if (frame()) break;
    if (tracker_) tracker_->stop();
    if (!ws_.save_error().empty())  // the marks are still only in memory: say so loudly
        throw InputError(ws_.annotations_path(), "the latest marks could not be saved: " + ws_.save_error());
    print_stats();
}

}  // namespace lt
