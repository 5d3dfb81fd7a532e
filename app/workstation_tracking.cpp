#include "app/workstation_tracking.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

#include "app/track_csv.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"
#include "io/projection_io.h"
#include "tracking/backend_factory.h"

namespace lt {

std::vector<TrackRow> pending_rows(const CbctGeometry& g) {
    std::vector<TrackRow> rows;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < g.projections.size(); ++i) {
        TrackRow r;
        r.index = int(i);
        r.angle_deg = g.projections[i].angle_deg;
        r.u_px = r.v_px = r.cc_first = r.cc_second = nan;
        r.status = "pending";
        rows.push_back(r);
    }
    return rows;
}

BackgroundTracker::BackgroundTracker(const Scene& scene, const CbctGeometry& geometry, GlContext* gl,
                                     bool gl_required)
    : scene_(scene), geometry_(geometry), gl_(gl), gl_required_(gl_required) {}

BackgroundTracker::~BackgroundTracker() { stop(); }

void BackgroundTracker::stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    gl_run_.reset();
    running_ = false;
}

void BackgroundTracker::start(std::size_t first, const TrackerOptions& opts) {
    stop();
    stop_ = false;
    done_ = 0;
    first_ = std::min(first, total());
    {
        std::lock_guard<std::mutex> lock(mutex_);
        error_.clear();
    }
    running_ = true;
    if (gl_) {
        try {
            gl_run_ = make_run(first_, opts);
            return;
        } catch (const GlError& e) {
            if (gl_required_) {
                fail(e);
                return;
            }
            std::fprintf(stderr, "lungtrack view: note: the tracker cannot compute in this window's GL context (%s); "
                                 "tracking on a CPU thread\n", printable(e.what()).c_str());
            gl_ = nullptr;  // this run and the next ones
        } catch (const std::exception& e) {
            fail(e);
            return;
        }
    }
    thread_ = std::thread([this, opts] { run_thread(first_, opts); });
}

std::unique_ptr<BackgroundTracker::Run> BackgroundTracker::make_run(std::size_t first, TrackerOptions opts) const {
    auto run = std::make_unique<Run>();
    // The same DRR method as `lungtrack track` chooses by default.
    BackendChoice choice;
    choice.kind = gl_ ? BackendKind::Gl : BackendKind::Cpu;
    choice.drr_method = default_tracking_drr_method(scene_.full.mu.grid);
    run->backend = make_backend(scene_, choice, gl_);
    opts.keep_images = true;  // the view shows the DRR window and the intensified region
    run->opts = opts;
    run->tracker = std::make_unique<Tracker>(*run->backend, scene_, geometry_, opts);
    run->next = first;
    run->t0 = std::chrono::steady_clock::now();
    return run;
}

void BackgroundTracker::fail(const std::exception& e) {
    // Reported in the view; the rows finished so far stay.
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = e.what();
    running_ = false;
}

void BackgroundTracker::run_thread(std::size_t first, TrackerOptions opts) {
    try {
        const auto run = make_run(first, opts);
        while (run->next < geometry_.projections.size() && !stop_)
            if (!track_one(*run)) std::this_thread::sleep_for(std::chrono::duration<double>(follow_.poll_s));
    } catch (const std::exception& e) {
        fail(e);
    }
    running_ = false;
}

void BackgroundTracker::step(double budget_s) {
    if (!gl_run_ || !running_) return;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        do {
            if (gl_run_->next >= geometry_.projections.size()) {
                gl_run_.reset();
                running_ = false;
                return;
            }
            if (!track_one(*gl_run_)) return;  // follow: the frame is not there yet; the UI goes on
        } while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < budget_s);
    } catch (const std::exception& e) {
        gl_run_.reset();
        fail(e);
    }
}

bool BackgroundTracker::track_one(Run& run) {
    const std::size_t i = run.next;
    ImageF proj;
    if (follow_.follow) {
        if (!run.wait || run.wait->index() != i) run.wait.emplace(geometry_, geometry_.projections.size(), follow_, i);
        switch (run.wait->poll()) {
            case FrameWait::State::Waiting: return false;
            case FrameWait::State::TimedOut:
                throw InputError(frame_path(geometry_, i), "no new frame for " + std::to_string(int(follow_.timeout_s)) +
                                                               " s, following stopped (" + run.wait->why() + ")");
            case FrameWait::State::Skipped: {
                std::lock_guard<std::mutex> lock(mutex_);
                skipped_.push_back(SkippedFrame{i, run.wait->why()});
                ++run.next;
                run.wait.reset();
                return true;  // gone on without it: the next frame is looked at at once
            }
            case FrameWait::State::Ready: break;
        }
        proj = std::move(run.wait->take().image);
        run.wait.reset();
    } else {
        proj = load_projection(geometry_, i);
    }
    ++run.next;
    ComputeBackend& backend = *run.backend;
    const TrackerOptions& opts = run.opts;
    TrackResult res = run.tracker->track(i, proj);
    auto imgs = std::make_shared<TrackImages>();
    // The NCC maps for the view: both searches again around what was found (the tracker
    // keeps only the peaks); their images are released by the next track().
    const ImageF& W = res.window_image;
    if (!W.empty() && !res.first.empty()) {
        const int R = std::max(8, opts.search_radius_px);
        const RectI valid{0, 0, proj.width - W.width + 1, proj.height - W.height + 1};
        const RectI cand = RectI{res.first.x - R, res.first.y - R, 2 * R + 1, 2 * R + 1}.intersect(valid);
        if (!cand.empty()) {
            backend.search_images(W, proj, cand, 0.0, &imgs->ncc_first);
            imgs->ncc_first_at = RectI{cand.x + W.width / 2, cand.y + W.height / 2, cand.w, cand.h};
        }
    }
    const ImageF& T = res.tumor_template;
    if (!T.empty() && !res.intensified.empty() && T.width <= res.intensified.width &&
        T.height <= res.intensified.height) {
        backend.search_images(T, res.intensified,
                              RectI{0, 0, res.intensified.width - T.width + 1, res.intensified.height - T.height + 1}, 0.0,
                              &imgs->ncc_second);
    }
    imgs->drr_window = std::move(res.window_image);
    imgs->intensified = std::move(res.intensified);
    res.window_image = res.tumor_template = res.intensified = ImageF{};
    TrackRow row = to_track_row(res);
    {
        std::lock_guard<std::mutex> lock(mutex_);
        pending_.push_back(std::move(row));
        images_[int(i)] = std::move(imgs);
        results_[int(i)] = std::move(res);
    }
    ++done_;
    seconds_per_projection_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - run.t0).count() / double(done_.load());
    return true;
}

std::vector<SkippedFrame> BackgroundTracker::skipped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return skipped_;
}

std::vector<TrackRow> BackgroundTracker::take_new_rows() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<TrackRow> out;
    out.swap(pending_);
    return out;
}

std::shared_ptr<const TrackImages> BackgroundTracker::images(int index) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = images_.find(index);
    return it == images_.end() ? nullptr : it->second;
}

bool BackgroundTracker::all_results(std::vector<TrackResult>& out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    out.clear();
    for (std::size_t i = 0; i < total(); ++i) {
        const auto it = results_.find(int(i));
        if (it != results_.end()) {
            out.push_back(it->second);
            continue;
        }
        // A frame the followed scan went on without has no row, as in `track`'s track.csv.
        const bool skipped = std::any_of(skipped_.begin(), skipped_.end(), [i](const SkippedFrame& k) { return k.index == i; });
        if (!skipped) return false;
    }
    return true;
}

std::string BackgroundTracker::error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
}
}  // namespace lt
