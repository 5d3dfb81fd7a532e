// The tracking loop of `lungtrack track` (issue #15): projections from the loader's thread
// (app/frame_feed.h) through one tracker, with the setup registration
// (tracking/pose_registration.h) off the critical path. While it runs on a thread of its own the
// first frames are tracked on the plan's scene, on a thread of the lowest priority (so the
// registration is not slowed: they use the core it leaves idle), and kept; once its outcome is known, a pose that
// was kept moves the plan, the scene and tracker are made again from it and those frames are
// tracked again, so the results are exactly those of a run that knew the pose from the start.
// A registration that keeps the plan costs the tracker nothing. The provisional frames are
// bounded (max_provisional, and the memory budget): past them the tracker waits for the pose.
#pragma once
#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/frame_feed.h"
#include "core/geometry.h"
#include "core/volume.h"
#include "renderer/scene.h"
#include "tracking/backend_factory.h"
#include "tracking/pose_registration.h"
#include "tracking/tracker.h"

namespace lt {

// The scene, its compute backend and the tracker over them (the tracker refers to both).
struct TrackerStack {
    Scene scene;
    std::unique_ptr<ComputeBackend> backend;
    std::unique_ptr<Tracker> tracker;
};

// On the CPU only the volumes the tracker reads (make_tracking_scene); GL uploads all three.
std::unique_ptr<TrackerStack> make_tracker_stack(const VolumeF& ct, const VolumeU8& label, const CbctGeometry& geometry,
                                                 const BackendChoice& choice, const TrackerOptions& topt);
// ... on a scene made already (renderer/scene.h placed_scene).
std::unique_ptr<TrackerStack> make_tracker_stack(Scene scene, const CbctGeometry& geometry, const BackendChoice& choice,
                                                 const TrackerOptions& topt);

// The registration running beside the tracker: `ready` says whether its outcome is known (asked
// before each provisional frame), `get` waits for it and returns it (called once). Empty: none runs.
struct PoseSource {
    std::function<bool()> ready;
    std::function<PoseRegistration()> get;
};

struct TrackPlan {
    const CbctGeometry* geometry = nullptr;
    std::size_t n = 0;          // projections to track
    VolumeF ct;                 // the plan; posed in place when a registration's pose is kept
    VolumeU8 label;
    BackendChoice choice;
    TrackerOptions topt;
};

struct PipelineOptions {
    FollowOptions follow;
    std::string live_path;            // follow: each row appended here as it is found ("" none)
    bool quiet = true;                // no progress bar
    // Frames tracked on the plan while the registration runs, at most (each kept whole, to be
    // tracked again): about 4 s of one quiet core's tracking, three times what the registration
    // takes beside it; past them the tracker waits.
    std::size_t max_provisional = 128;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();  // the command's start
    double not_counted_s = 0.0;       // of the time since `start`, not the command's (follow: waiting for the scan)
};

// What the tracking loop measured besides the results.
struct TrackRun {
    std::vector<TrackResult> results;
    StageTimes sum;                   // of the results kept
    double load_s = 0.0;              // reading and decoding projections (the loader's thread)
    double wait_s = 0.0;              // the tracker waiting for the next frame
    double pose_wait_s = 0.0;         // ... for the registration (past max_provisional, or at the end)
    double track_s = 0.0;             // the whole loop
    double first_result_s = NAN;      // command start to the first tracked projection that stands
    double first_provisional_s = NAN; // ... to the first tracked on the plan while the registration ran
    std::size_t provisional = 0;      // frames tracked before the pose was known
    std::size_t retracked = 0;        // of them tracked again on the posed plan
    std::optional<PoseRegistration> pose;  // the registration's outcome (none asked: nullopt)
    std::vector<double> latency_ms;   // follow: a file's completion to its row in live_path
    std::map<std::string, int> status_counts;
    std::size_t full_searches = 0;
    std::string ended_early;          // follow: why the scan ended before its planned frames
    std::vector<SkippedFrame> skipped;  // follow: planned frames gone on without (no row)
};

// Tracks frames 0..n-1 in order, starting on `stack` (made from plan.ct/label as they are).
// `pose`: empty when no registration runs. On return `stack` is the one the results come from
// and plan.ct/label are posed when the registration's pose was kept.
TrackRun run_tracking(TrackPlan& plan, std::unique_ptr<TrackerStack>& stack, const PoseSource& pose,
                      const PipelineOptions& opts);

}  // namespace lt
