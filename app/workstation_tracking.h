// `lungtrack view` with the same inputs as `track`: the tracker runs on a background thread
// (CPU backend: the window's GL context belongs to the UI thread) and the view fills in as
// projections finish. It can be restarted from any projection with new options (re-run).
#pragma once
#include <atomic>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "app/workstation_data.h"
#include "core/geometry.h"
#include "renderer/scene.h"
#include "tracking/tracker.h"

namespace lt {

// A tracker result in the view's terms.
TrackRow to_track_row(const TrackResult& r);


class BackgroundTracker {
public:
    // scene and geometry must outlive this object. Nothing runs until start().
    BackgroundTracker(const Scene& scene, const CbctGeometry& geometry);
    ~BackgroundTracker();  // stops and joins
    BackgroundTracker(const BackgroundTracker&) = delete;
    BackgroundTracker& operator=(const BackgroundTracker&) = delete;

    // (Re)starts at projection `first` (a fresh tracker: full search first) and runs to the end.
    void start(std::size_t first, const TrackerOptions& opts);
    void stop();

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

private:
    void run(std::size_t first, TrackerOptions opts);

    const Scene& scene_;
    const CbctGeometry& geometry_;
    std::thread thread_;
    std::atomic<bool> stop_{false}, running_{false};
    std::atomic<std::size_t> done_{0};
    std::atomic<double> seconds_per_projection_{0.0};
    std::size_t first_ = 0;
    mutable std::mutex mutex_;
    std::vector<TrackRow> pending_;
    std::map<int, std::shared_ptr<const TrackImages>> images_;
    std::string error_;
};

// All rows of a geometry as "pending" (no result yet), for a view that fills in.
std::vector<TrackRow> pending_rows(const CbctGeometry& g);

// track.csv with the DESIGN.md columns (what the view knows), atomic.
void write_track_csv_minimal(const std::string& path, const std::vector<TrackRow>& rows);

}  // namespace lt
