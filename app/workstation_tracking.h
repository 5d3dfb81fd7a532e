// `lungtrack view` with the same inputs as `track`: the view fills in as projections finish.
// Two ways to run: on a background thread with the CPU backend, or (given the window's GL
// context) on the UI thread with the GL backend, a time slice per frame between the compute
// passes and the UI draw — one context for both, as the GL context is current on one thread
// only. Either can be restarted from any projection with new options (re-run).
#pragma once
#include <atomic>
#include <chrono>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/frame_feed.h"
#include "app/workstation_data.h"
#include "core/geometry.h"
#include "renderer/gl_context.h"
#include "renderer/scene.h"
#include "tracking/backend.h"
#include "tracking/tracker.h"

namespace lt {



class BackgroundTracker {
public:
    // scene, geometry (and gl) must outlive this object. Nothing runs until start(). With `gl`
    // the work happens in step() on the thread where gl is current; else on a thread of its own.
    // When the GL backend cannot be made in `gl` (GlError), start() fails unless !gl_required:
    // then it says so in one line on stderr and runs on the CPU thread from then on.
    BackgroundTracker(const Scene& scene, const CbctGeometry& geometry, GlContext* gl = nullptr,
                      bool gl_required = true);
    ~BackgroundTracker();  // stops and joins
    BackgroundTracker(const BackgroundTracker&) = delete;
    BackgroundTracker& operator=(const BackgroundTracker&) = delete;

    // (Re)starts at projection `first` (a fresh tracker: full search first) and runs to the end.
    void start(std::size_t first, const TrackerOptions& opts);
    // Follow a scan being written (`view --follow`, app/frame_feed.h): a frame not there yet, or
    // not yet whole, is waited for (GL mode: tried again at the next step); a run that gets no
    // new frame for opts.timeout_s stops with that as its error. Before start().
    void set_follow(const FollowOptions& opts) { follow_ = opts; }
    void stop();
    // GL mode: tracks projections until `budget_s` has passed (at least one per call while
    // running). A no-op in thread mode.
    void step(double budget_s);
    bool on_gl() const { return gl_ != nullptr; }

    // Rows finished since the last call (thread-safe).
    std::vector<TrackRow> take_new_rows();
    std::size_t done() const { return done_.load(); }        // finished in the current run
    std::size_t first() const { return first_; }
    std::size_t total() const { return geometry_.projections.size(); }
    bool running() const { return running_.load(); }
    // The InputError text that stopped the run (a bad projection file), empty otherwise.
    std::string error() const;
    double seconds_per_projection() const { return seconds_per_projection_.load(); }
    // The images of projection `index` from the latest run that reached it (null when none).
    std::shared_ptr<const TrackImages> images(int index) const;
    // Every projection's full result (latest run wins), in index order, when each projection
    // has one or was skipped (follow: no row for it, as `track` writes); false when some have
    // none (rows read from an earlier track.csv).
    bool all_results(std::vector<TrackResult>& out) const;
    // Follow: the planned frames the scan went on without (dropped or unreadable), in order.
    std::vector<SkippedFrame> skipped() const;

private:
    // One run's state: the backend, the tracker and where it has got to.
    struct Run {
        std::unique_ptr<ComputeBackend> backend;
        std::unique_ptr<Tracker> tracker;
        TrackerOptions opts;
        std::size_t next = 0;
        std::chrono::steady_clock::time_point t0;
        std::optional<FrameWait> wait;  // follow: the wait for frame `next`, since the previous one came
    };
    std::unique_ptr<Run> make_run(std::size_t first, TrackerOptions opts) const;
    // Tracks run.next and publishes its row; false (follow) when that frame is not ready yet.
    bool track_one(Run& run);
    void fail(const std::exception& e);
    void run_thread(std::size_t first, TrackerOptions opts);

    const Scene& scene_;
    const CbctGeometry& geometry_;
    GlContext* gl_ = nullptr;
    bool gl_required_ = true;
    FollowOptions follow_;
    std::unique_ptr<Run> gl_run_;  // GL mode's current run
    std::thread thread_;
    std::atomic<bool> stop_{false}, running_{false};
    std::atomic<std::size_t> done_{0};
    std::atomic<double> seconds_per_projection_{0.0};
    std::size_t first_ = 0;
    mutable std::mutex mutex_;
    std::vector<TrackRow> pending_;
    std::map<int, std::shared_ptr<const TrackImages>> images_;
    std::map<int, TrackResult> results_;  // without their images
    std::string error_;
    std::vector<SkippedFrame> skipped_;
};

// All rows of a geometry as "pending" (no result yet), for a view that fills in.
std::vector<TrackRow> pending_rows(const CbctGeometry& g);


}  // namespace lt
