#include "app/workstation_tracking.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/projection_io.h"
#include "tracking/cpu_backend.h"

namespace lt {

TrackRow to_track_row(const TrackResult& r) {
    TrackRow t;
    t.index = int(r.index);
    t.angle_deg = r.angle_deg;
    t.u_px = r.u_px;
    t.v_px = r.v_px;
    t.cc_first = r.cc_first;
    t.cc_second = r.cc_second;
    t.status = r.status;
    t.first = r.first;
    t.second = r.second;
    return t;
}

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

BackgroundTracker::BackgroundTracker(const Scene& scene, const CbctGeometry& geometry) : scene_(scene), geometry_(geometry) {}

BackgroundTracker::~BackgroundTracker() { stop(); }

void BackgroundTracker::stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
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
    thread_ = std::thread([this, opts] { run(first_, opts); });
}

void BackgroundTracker::run(std::size_t first, TrackerOptions opts) {
    try {
        CpuBackend backend(scene_);
        opts.keep_images = true;  // the view shows the DRR window and the intensified region
        Tracker tracker(backend, scene_, geometry_, opts);
        const auto t0 = std::chrono::steady_clock::now();
        for (std::size_t i = first; i < geometry_.projections.size() && !stop_; ++i) {
            const ImageF proj = load_projection(geometry_, i);
            TrackResult res = tracker.track(i, proj);
            auto imgs = std::make_shared<TrackImages>();
            // The NCC maps for the view: both searches again around what was found (the tracker
            // keeps only the peaks). Each track() sets its own target, so this cannot disturb it.
            const ImageF& W = res.window_image;
            if (!W.empty() && !res.first.empty()) {
                const int R = std::max(8, opts.search_radius_px);
                const RectI valid{0, 0, proj.width - W.width + 1, proj.height - W.height + 1};
                const RectI cand = RectI{res.first.x - R, res.first.y - R, 2 * R + 1, 2 * R + 1}.intersect(valid);
                if (!cand.empty()) {
                    backend.set_target(proj);
                    backend.search(W, cand, 0.0, &imgs->ncc_first);
                    imgs->ncc_first_at = RectI{cand.x + W.width / 2, cand.y + W.height / 2, cand.w, cand.h};
                }
            }
            const ImageF& T = res.tumor_template;
            if (!T.empty() && !res.intensified.empty() && T.width <= res.intensified.width &&
                T.height <= res.intensified.height) {
                backend.set_target(res.intensified);
                backend.search(T, RectI{0, 0, res.intensified.width - T.width + 1, res.intensified.height - T.height + 1},
                               0.0, &imgs->ncc_second);
            }
            imgs->drr_window = std::move(res.window_image);
            imgs->intensified = std::move(res.intensified);
            TrackRow row = to_track_row(res);
            {
                std::lock_guard<std::mutex> lock(mutex_);
                pending_.push_back(std::move(row));
                images_[int(i)] = std::move(imgs);
            }
            ++done_;
            seconds_per_projection_ =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / double(done_.load());
        }
    } catch (const std::exception& e) {
        // Reported in the view; the rows finished so far stay.
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = e.what();
    }
    running_ = false;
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

std::string BackgroundTracker::error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
}

void write_track_csv_minimal(const std::string& path, const std::vector<TrackRow>& rows) {
    std::ostringstream o;
    o << "index,angle_deg,u_px,v_px,cc_first,cc_second,status,first_x,first_y,first_w,first_h,second_x,second_y,"
         "second_w,second_h\n";
    auto num = [](double v, int digits) {
        if (std::isnan(v)) return std::string("nan");
        char b[64];
        std::snprintf(b, sizeof b, "%.*f", digits, v);
        return std::string(b);
    };
    for (const TrackRow& r : rows) {
        o << r.index << ',' << num(r.angle_deg, 4) << ',' << num(r.u_px, 4) << ',' << num(r.v_px, 4) << ','
          << num(r.cc_first, 6) << ',' << num(r.cc_second, 6) << ',' << r.status << ',' << r.first.x << ',' << r.first.y
          << ',' << r.first.w << ',' << r.first.h << ',' << r.second.x << ',' << r.second.y << ',' << r.second.w << ','
          << r.second.h << '\n';
    }
    write_text_atomically(path, o.str());
}

}  // namespace lt
