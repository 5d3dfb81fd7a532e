#include "app/track_pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <thread>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "app/progress.h"
#include "app/track_csv.h"
#include "core/errors.h"
#include "core/memory_budget.h"
#include "renderer/attenuation.h"

namespace lt {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Linux: the nice value is per thread and inherited by the threads it starts. Best effort.
void lower_this_threads_priority() { (void)setpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)), 19); }

// Stage sums, statuses and counts of the results kept (frames tracked again count once).
void tally(TrackRun& run) {
    run.sum = StageTimes{};
    run.status_counts.clear();
    run.full_searches = 0;
    for (const TrackResult& r : run.results) {
        run.sum.drr_s += r.times.drr_s;
        run.sum.first_search_s += r.times.first_search_s;
        run.sum.intensify_s += r.times.intensify_s;
        run.sum.second_search_s += r.times.second_search_s;
        ++run.status_counts[track_status_name(r.status)];
        run.full_searches += r.full_search;
    }
}

std::size_t untrusted(const std::vector<TrackResult>& results) {
    return std::size_t(std::count_if(results.begin(), results.end(), [](const TrackResult& r) {
        return r.status == TrackStatus::Weak || r.status == TrackStatus::Lost || r.status == TrackStatus::NoTumor;
    }));
}

}  // namespace

std::unique_ptr<TrackerStack> make_tracker_stack(const VolumeF& ct, const VolumeU8& label, const CbctGeometry& geometry,
                                                 const BackendChoice& choice, const TrackerOptions& topt) {
    const bool breathing = topt.breathing_reference;  // only the breathing reference reads it
    return make_tracker_stack(choice.kind == BackendKind::Cpu ? make_tracking_scene(ct, label, kMuWaterPerMm, breathing)
                                                              : make_scene(ct, label, kMuWaterPerMm, breathing),
                              geometry, choice, topt);
}

std::unique_ptr<TrackerStack> make_tracker_stack(Scene scene, const CbctGeometry& geometry, const BackendChoice& choice,
                                                 const TrackerOptions& topt) {
    auto s = std::make_unique<TrackerStack>();
    s->scene = std::move(scene);
    s->backend = make_backend(s->scene, choice);
    s->tracker = std::make_unique<Tracker>(*s->backend, s->scene, geometry, topt);
    return s;
}

namespace {

// DIR/track.live.csv of --follow, or none. Live rows are final when written, so no pose may be pending.
std::FILE* open_live_rows(const std::string& path, bool pose_pending) {
    if (path.empty()) return nullptr;
    if (pose_pending) throw std::logic_error("run_tracking: live rows are final, a pending pose could change them");
    std::FILE* live = std::fopen(path.c_str(), "w");
    if (!live) throw OutputError(path, "cannot open for writing");
    return live;
}

// One result's row, appended and flushed (the header before the first).
void write_live_row(std::FILE* live, const std::string& path, const TrackResult& r, const CbctGeometry& g, bool first) {
    const std::string text = track_csv({r}, {}, g);
    const std::size_t row = first ? 0 : text.find('\n') + 1;
    if (std::fputs(text.c_str() + row, live) < 0 || std::fflush(live) != 0) throw OutputError(path, "write failed");
}

// Milliseconds from a file's completion to now (the live latency), never negative.
double ms_since(std::chrono::system_clock::time_point complete) {
    return std::max(0.0, std::chrono::duration<double, std::milli>(std::chrono::system_clock::now() - complete).count());
}

// `work` on a thread of the lowest priority (threads it starts inherit it), its exception rethrown here.
template <class Work>
void run_at_lowest_priority(Work& work) {
    std::exception_ptr error;
    std::thread t([&] {
        try {
            lower_this_threads_priority();
            work();
        } catch (...) {
            error = std::current_exception();
        }
    });
    t.join();
    if (error) std::rethrow_exception(error);
}

// The plan posed, and the tracker made again on its scene placed on the moved grid: the pose moves
// the grid, not the voxels, so the volumes (the breathing region among them, 0.7-1.2 s to make) are kept.
void pose_plan(TrackPlan& plan, std::unique_ptr<TrackerStack>& stack, const RigidPose& pose) {
    apply_setup_pose(pose, plan.ct, plan.label);
    Scene scene = std::move(stack->scene);
    stack.reset();  // the backend's images of the old placement go first
    stack = make_tracker_stack(placed_scene(std::move(scene), plan.ct, plan.label), *plan.geometry, plan.choice, plan.topt);
}

}  // namespace

TrackRun run_tracking(TrackPlan& plan, std::unique_ptr<TrackerStack>& stack, const PoseSource& pose,
                      const PipelineOptions& opts) {
    const CbctGeometry& g = *plan.geometry;
    TrackRun run;
    run.results.reserve(plan.n);
    const auto since_start = [&] { return seconds_since(opts.start) - opts.not_counted_s; };
    Progress bar(opts.follow.follow ? "follow" : "track", plan.n, opts.quiet);
    std::FILE* live = open_live_rows(opts.live_path, bool(pose.ready));
    bool pending = bool(pose.ready);
    std::vector<FedFrame> kept;  // the provisional frames, to be tracked again on a posed plan
    const auto keep = [&](TrackResult r) {
        if (std::isnan(run.first_result_s) && !pending) run.first_result_s = since_start();
        if (std::isnan(run.first_provisional_s) && pending) run.first_provisional_s = since_start();
        run.results.push_back(std::move(r));
        bar.update(run.results.size(), "weak " + std::to_string(untrusted(run.results)));
    };
    // The kept frames within a quarter of the memory budget, as the feed's queue.
    const std::size_t frame_bytes = std::size_t(std::max(1, g.detector.cols)) * std::size_t(std::max(1, g.detector.rows)) * 4;
    const std::size_t max_kept = std::min(opts.max_provisional, memory_budget_bytes() / 4 / frame_bytes);
    FrameFeed feed(g, plan.n, opts.follow);
    const auto t_track = Clock::now();
    // One frame from the feed through the current tracker; false at the end of the feed.
    const auto track_next = [&](bool provisional) {
        const auto t_wait = Clock::now();
        std::optional<FedFrame> f = feed.next();
        run.wait_s += seconds_since(t_wait);
        if (!f) return false;
        run.load_s += f->load_s;
        TrackResult r = stack->tracker->track(f->index, f->image);
        if (live) {
            write_live_row(live, opts.live_path, r, g, run.results.empty());
            run.latency_ms.push_back(ms_since(f->complete));
        }
        keep(std::move(r));
        if (provisional) {
            ++run.provisional;
            kept.push_back(std::move(*f));
        }
        return true;
    };

    bool more = true;
    if (pending) {
        // The provisional frames on a thread of the lowest priority (its DRR threads inherit it):
        // the registration keeps its core, and they take only what would be idle. GL: here, where
        // its context is current.
        const auto provisional_frames = [&] {
            while (kept.size() < max_kept && !pose.ready() && (more = track_next(true))) {}
        };
        if (plan.choice.kind == BackendKind::Cpu)
            run_at_lowest_priority(provisional_frames);
        else
            provisional_frames();
        // A kept pose poses the plan, makes the tracker again and tracks the kept frames again;
        // the plan kept, the provisional results stand.
        const auto t0 = Clock::now();
        PoseRegistration r = pose.get();
        run.pose_wait_s = seconds_since(t0);
        pending = false;
        if (r.applied) {
            pose_plan(plan, stack, r.pose);
            run.results.clear();
            for (const FedFrame& f : kept) keep(stack->tracker->track(f.index, f.image));
            run.retracked = kept.size();
        } else {
            run.first_result_s = run.first_provisional_s;
        }
        std::vector<FedFrame>().swap(kept);  // their memory back
        run.pose = std::move(r);
    }
    while (more && track_next(false)) {}
    run.track_s = seconds_since(t_track);
    run.ended_early = feed.end_reason();
    run.skipped = feed.skipped();
    if (live) std::fclose(live);
    tally(run);
    return run;
}

}  // namespace lt
