// `lungtrack view`: the QA workstation window over the results of `lungtrack track`.
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/args.h"
#include "app/commands.h"
#include "app/track_csv.h"
#include "app/ui/font.h"
#include "app/ui/rgba_image.h"
#include "app/window.h"
#include "app/workstation.h"
#include "app/workstation_script.h"
#include "app/workstation_tracking.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "renderer/gl_context.h"
#include "renderer/scene.h"
#include "renderer/ui_gl_backend.h"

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

}  // namespace

int cmd_view(const CommandArgs& argv) {
    const Args args(argv,
                    {"results", "out", "geometry", "groundtruth", "tolerance-mm", "script", "screenshot", "width",
                     "height", "ui-scale", "ct", "series", "tumor", "structure", "backend", "window-scale", "search-radius-px"},
                    {"hidden"});
    if (args.has("results") && args.has("out") && args.str("results") != args.str("out"))
        throw UsageError("view: give the results folder once (--results or --out)");
    const std::string results = args.has("results") ? args.str("results") : args.str("out");
    const std::string geometry_path = args.str("geometry");
    const double tolerance_mm = args.number_or("tolerance-mm", 2.0, 0.0, 1000.0);
    const int width = args.int_or("width", 1600, 320, 8192);
    const int height = args.int_or("height", 1000, 240, 8192);
    const int forced_scale = args.int_or("ui-scale", 0, 1, 8);
    const bool with_tracker = args.has("ct");
    if (with_tracker != args.has("tumor")) throw UsageError("view: --ct and --tumor go together");
    // gl: the window's own context runs the tracker's compute passes between frames (one context
    // for compute and UI); cpu: the tracker runs on a background thread.
    const std::string backend_name = args.str_or("backend", "gl");
    if (backend_name != "cpu" && backend_name != "gl")
        throw UsageError("option --backend: '" + backend_name + "' is not cpu or gl");
    TrackerOptions topt;
    topt.window_scale = args.number_or("window-scale", topt.window_scale, 1.2, 6.0);
    topt.search_radius_px = args.int_or("search-radius-px", topt.search_radius_px, 0, 256);

    // All inputs are read and checked before a window opens.
    const CbctGeometry geometry = read_geometry_input(geometry_path);
    const std::string csv_path = results + "/track.csv";
    const bool have_csv = std::filesystem::exists(csv_path);
    if (!have_csv && !with_tracker)
        throw InputError(csv_path, "missing (run 'lungtrack track' first, or give --ct and --tumor to track here)");
    std::vector<TrackRow> rows = have_csv ? read_track_csv(csv_path) : pending_rows(geometry);
    std::vector<GroundTruthRow> truth;
    if (args.has("groundtruth")) truth = read_groundtruth_csv(args.str("groundtruth"));
    std::unique_ptr<Scene> scene;
    CaseInfo case_info;
    if (with_tracker) {
        const VolumeF ct = read_ct_input(args.str("ct"), args.str_or("series", ""), &case_info);
        scene = std::make_unique<Scene>(
            make_scene(ct, read_tumor_input(args.str("tumor"), args.str_or("structure", ""), ct, case_info)));
    }
    std::unique_ptr<ScriptPlayer> script;
    if (args.has("script")) script = std::make_unique<ScriptPlayer>(read_script(args.str("script")));
    const std::string screenshot_path = args.str_or("screenshot", "");
    if (with_tracker) {
        std::error_code ec;
        std::filesystem::create_directories(results, ec);
        if (!std::filesystem::is_directory(results)) throw UsageError("cannot create results folder '" + results + "'");
    }

    // track.csv as `track` writes it when this view tracked every projection (truth columns
    // too, when the truth matches the geometry); else the columns the view knows.
    std::vector<TruthPoint> truth_points;
    if (!truth.empty()) {
        try {
            truth_points = match_truth(args.str("groundtruth"), truth, geometry);
        } catch (const InputError&) {
            truth_points.clear();  // the view shows what matches; the file gets no truth columns
        }
    }
    auto write_view_track_csv = [&](const BackgroundTracker& t, const std::vector<TrackRow>& shown) {
        std::vector<TrackResult> all;
        if (t.all_results(all))
            write_text_atomically(csv_path, track_csv(all, truth_points, geometry));
        else
            write_track_csv_minimal(csv_path, shown);
    };
    SeriesData data(geometry, std::move(rows), std::move(truth), tolerance_mm);
    Workstation ws(std::move(data), results + "/annotations.json",
                   [geometry](std::size_t index) { return load_projection(geometry, index); });
    ws.set_status_line("results: " + std::filesystem::path(results).filename().string());
    ws.set_rerun_defaults(topt.window_scale, topt.search_radius_px);

    WindowOptions wo;
    wo.width = width;
    wo.height = height;
    wo.title = "lungtrack view - " + (case_title(case_info).empty() ? "" : case_title(case_info) + " - ") + results;
    wo.visible = !args.flag("hidden");
    wo.vsync = !script && screenshot_path.empty();
    Window win(wo);
    // The window's context must be GL 4.5 core (GlError otherwise): the compute passes share it.
    const auto gl = GlContext::adopt_current("glfw");
    std::printf("view: %s\n", gl->describe().c_str());
    std::unique_ptr<BackgroundTracker> tracker;
    if (with_tracker) {
        tracker = std::make_unique<BackgroundTracker>(*scene, geometry, backend_name == "gl" ? gl.get() : nullptr);
        ws.set_images_lookup([t = tracker.get()](int index) { return t->images(index); });
        if (!have_csv) tracker->start(0, topt);
    }
    // True from the start, not read from running(): a fast tracker may finish before the
    // first frame, and the frame that sees it stopped writes track.csv.
    bool was_running = tracker && !have_csv;
    ui::Context ui;
    UiGlBackend backend(ui::make_font_atlas());

    std::vector<double> build_ms, draw_ms, load_ms;
    long frame_no = 0;
    const double script_dt_s = 1.0 / 60.0;  // scripted runs use a virtual clock: reproducible playback
    while (!win.should_close()) {
        win.poll(script ? nullptr : &ui);  // a script owns the input
        if (tracker) {
            tracker->step(0.025);  // GL mode: compute passes in this context, then the UI below
            ws.apply_rows(tracker->take_new_rows());
            const bool running = tracker->running();
            if (was_running && !running) {
                ws.apply_rows(tracker->take_new_rows());  // the last rows, taken after the thread ended
                if (tracker->error().empty()) {
                    write_view_track_csv(*tracker, ws.data().rows());
                    std::printf("view: tracked %zu projections (from %zu); results in %s\n", tracker->done(),
                                tracker->first(), csv_path.c_str());
                } else {
                    std::fprintf(stderr, "view: tracking stopped: %s\n", tracker->error().c_str());
                }
            }
            was_running = running;
            Workstation::TrackingStatus st;
            st.active = true;
            st.running = running;
            st.done = tracker->done();
            st.total = tracker->total();
            st.first = tracker->first();
            st.seconds_per_projection = tracker->seconds_per_projection();
            st.error = tracker->error();
            st.where = tracker->on_gl() ? "GL, this window's context" : "CPU, background thread";
            ws.set_tracking_status(st);
        }
        ScriptPlayer::FrameActions act;
        if (script) act = script->feed(ui, win.pixel_ratio(), tracker && (tracker->running() || was_running));
        const int fbw = win.framebuffer_width(), fbh = win.framebuffer_height();
        ui.set_scale(forced_scale > 0 ? forced_scale : win.ui_scale());

        const auto t0 = std::chrono::steady_clock::now();
        ui.begin_frame(fbw, fbh);
        ws.frame(ui, script ? double(frame_no) * script_dt_s : Window::time_s());
        ui.end_frame();
        // UI time without the file loading that a scrub triggers (reported apart).
        build_ms.push_back(std::max(0.0, ms_since(t0) - ws.last_frame_load_ms()));
        if (ws.last_frame_load_ms() > 0) load_ms.push_back(ws.last_frame_load_ms());

        for (const auto& [id, img] : ws.take_image_updates()) backend.upload_image(id, *img);
        const auto t1 = std::chrono::steady_clock::now();
        backend.draw(ui.commands(), fbw, fbh);
        glFinish();  // so the draw time includes the GPU (llvmpipe: the CPU) work
        draw_ms.push_back(ms_since(t1));
        if (build_ms.size() > 1) ws.set_frame_times(percentile(build_ms, 0.5), percentile(draw_ms, 0.5));
        if (ui.commands().overflowed) std::fprintf(stderr, "view: UI command list full; frame %ld incomplete\n", frame_no);

        if (!act.screenshot.empty()) save_screenshot(act.screenshot, fbw, fbh);
        if (auto idx = ws.take_export_request()) {
            // The frame as shown, and the float images behind it (as the tracker computed them).
            const std::string dir = results + "/export";
            std::error_code ec;
            std::filesystem::create_directories(dir, ec);
            char number[16];  // only the number goes through a fixed buffer: paths have no length limit
            std::snprintf(number, sizeof number, "%04d", *idx);
            const std::string stem = dir + "/" + number;
            try {
                save_screenshot(stem + "_view.png", fbw, fbh);
                int n = 1;
                if (!ws.current_projection().empty()) write_exr(stem + "_projection.exr", ws.current_projection()), ++n;
                if (const auto& t = ws.current_track_images()) {
                    const std::pair<const char*, const ImageF*> parts[] = {{"_drr_window.exr", &t->drr_window},
                                                                           {"_intensified.exr", &t->intensified},
                                                                           {"_ncc_first.exr", &t->ncc_first},
                                                                           {"_ncc_second.exr", &t->ncc_second}};
                    for (const auto& [suffix, img] : parts)
                        if (!img->empty()) write_exr(stem + suffix, *img), ++n;
                }
                ws.set_export_note("exported " + std::to_string(n) + " files for #" + std::to_string(*idx));
                std::printf("view: exported %d files to %s_*\n", n, stem.c_str());
            } catch (const std::exception& e) {
                ws.set_export_note(std::string("export failed: ") + e.what());
            }
        }
        const bool final_shot = !screenshot_path.empty() && (act.quit || (!script && frame_no == 2));
        if (final_shot) save_screenshot(screenshot_path, fbw, fbh);
        win.swap();
        ++frame_no;
        if (act.quit || final_shot) break;
        if (auto rr = ws.take_rerun_request(); rr && tracker) {
            TrackerOptions o = topt;
            o.window_scale = rr->window_scale;
            o.search_radius_px = rr->search_radius_px;
            tracker->stop();
            std::vector<TrackRow> redo;  // shown as pending until the new results arrive
            for (const TrackRow& r : pending_rows(geometry))
                if (std::size_t(r.index) >= rr->first_index) redo.push_back(r);
            ws.apply_rows(tracker->take_new_rows());
            ws.apply_rows(redo);
            tracker->start(rr->first_index, o);
            was_running = true;
            std::printf("view: re-tracking from projection %zu (window scale %.2f, search radius %d px)\n",
                        rr->first_index, o.window_scale, o.search_radius_px);
        }
    }
    if (tracker) tracker->stop();
    if (!ws.save_error().empty())  // the marks are still only in memory: say so loudly
        throw InputError(ws.annotations_path(), "the latest marks could not be saved: " + ws.save_error());
    std::printf("view: %ld frames at %dx%d (scale %d); UI build median %.3f ms (p95 %.3f), GL draw median %.3f ms (p95 %.3f), "
                "projection load median %.1f ms (%zu loads)\n",
                frame_no, win.framebuffer_width(), win.framebuffer_height(), ui.scale(), percentile(build_ms, 0.5),
                percentile(build_ms, 0.95), percentile(draw_ms, 0.5), percentile(draw_ms, 0.95), percentile(load_ms, 0.5),
                load_ms.size());
    return 0;
}

}  // namespace lt
