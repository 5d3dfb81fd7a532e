// The tracking loop with the setup registration beside it (app/track_pipeline.h): frames tracked
// on the plan while the pose is not known yet, then tracked again on the posed plan, must end
// exactly as a run that knew the pose from the start (and as one whose plan was posed by hand);
// a registration that keeps the plan leaves the provisional results standing. The pose's
// arrival is scripted (ready after k frames), so the test does not depend on timing.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

#include <unistd.h>

#include "app/track_pipeline.h"
#include "io/case_inputs.h"
#include "io/projection_io.h"
#include "support/test_support.h"

namespace lt {
namespace {

struct Case {
    CbctGeometry geometry;
    VolumeF ct;
    VolumeU8 label;
    PoseRegistration pose;
};

// A small series with a setup rotation the registration recovers (applied), registered once.
const Case& rotated_case() {
    static const Case c = [] {
        Case k;
        const std::string d = test::scratch_dir("track_pipeline_" + std::to_string(getpid()));
        const test::RunResult r =
            test::run_lungtrack("synth --preset small --seed 1 --projections 36 --setup-rotation-deg 1.5,-1.5,1.5 --out " + d);
        EXPECT_EQ(r.exit_status, 0) << r.output;
        k.geometry = read_geometry_input(d + "/geometry.json");
        k.ct = read_ct_input(d + "/ct.mha");
        k.label = read_tumor_input(d + "/tumor.mha", "", k.ct);
        k.pose = register_setup_pose(k.ct, k.label, k.geometry, k.geometry.projections.size(),
                                     [&](std::size_t i) { return load_projection(k.geometry, i); });
        return k;
    }();
    return c;
}

struct Outcome {
    TrackRun run;
    glm::dvec3 centroid_mm{0.0};
};

// Tracks the case's series; the registration is ready when asked after `polls_before` unready
// answers (or waited for at the cap, or the series' end); none at all when `registration` is null. `posed_by_hand`: the plan
// posed before the tracker is made (the pose known from the start, without the pipeline).
Outcome track(const Case& k, const PoseRegistration* registration, int polls_before, std::size_t max_provisional,
              bool posed_by_hand = false) {
    TrackPlan plan{&k.geometry, k.geometry.projections.size(), k.ct, k.label, BackendChoice{}, TrackerOptions{}};
    plan.choice.drr_method = default_tracking_drr_method(plan.ct.grid);
    if (posed_by_hand) apply_setup_pose(k.pose.pose, plan.ct, plan.label);
    std::unique_ptr<TrackerStack> stack = make_tracker_stack(plan.ct, plan.label, k.geometry, plan.choice, plan.topt);
    int asked = 0;
    PoseSource source;
    if (registration) {
        source.ready = [&] { return asked++ >= polls_before; };
        source.get = [&] { return *registration; };
    }
    PipelineOptions po;
    po.max_provisional = max_provisional;
    Outcome o;
    o.run = run_tracking(plan, stack, source, po);
    o.centroid_mm = stack->scene.tumor_centroid_mm;
    return o;
}

void expect_same_results(const Outcome& a, const Outcome& b) {
    ASSERT_EQ(a.run.results.size(), b.run.results.size());
    EXPECT_EQ(a.centroid_mm, b.centroid_mm);
    for (std::size_t i = 0; i < a.run.results.size(); ++i) {
        const TrackResult &x = a.run.results[i], &y = b.run.results[i];
        EXPECT_EQ(x.index, y.index);
        // Bit for bit: NaN-safe equality of positions and scores.
        const auto same = [](double p, double q) { return (std::isnan(p) && std::isnan(q)) || p == q; };
        EXPECT_TRUE(same(x.u_px, y.u_px) && same(x.v_px, y.v_px)) << "frame " << i;
        EXPECT_TRUE(same(x.cc_first, y.cc_first) && same(x.cc_second, y.cc_second)) << "frame " << i;
        EXPECT_EQ(x.status, y.status) << "frame " << i;
    }
}

TEST(TrackPipeline, FramesTrackedBeforeAKeptPoseEndAsWithThePoseFromTheStart) {
    const Case& k = rotated_case();
    ASSERT_TRUE(k.pose.applied) << k.pose.note;
    const Outcome by_hand = track(k, nullptr, 0, 128, true);
    const Outcome at_start = track(k, &k.pose, 0, 128);
    EXPECT_EQ(at_start.run.provisional, 0u);
    expect_same_results(at_start, by_hand);
    const Outcome late = track(k, &k.pose, 10, 128);  // 10 frames on the plan, then the pose
    EXPECT_EQ(late.run.provisional, 10u);
    EXPECT_EQ(late.run.retracked, 10u);
    expect_same_results(late, by_hand);
    const Outcome capped = track(k, &k.pose, 1000, 4);  // the tracker waits for the pose after 4
    EXPECT_EQ(capped.run.provisional, 4u);
    EXPECT_EQ(capped.run.retracked, 4u);
    expect_same_results(capped, by_hand);
    const Outcome after_all = track(k, &k.pose, 1000, 1000);  // the pose after the last frame
    EXPECT_EQ(after_all.run.retracked, k.geometry.projections.size());
    expect_same_results(after_all, by_hand);
    ASSERT_TRUE(late.run.pose.has_value());
    EXPECT_TRUE(late.run.pose->applied);
    EXPECT_TRUE(std::isfinite(late.run.first_result_s) && std::isfinite(late.run.first_provisional_s));
    EXPECT_TRUE(late.run.first_provisional_s <= late.run.first_result_s);
    // The rotation matters here: the plan's own results differ, or the test proves nothing.
    const Outcome plan = track(k, nullptr, 0, 128);
    bool differs = false;
    for (std::size_t i = 0; i < plan.run.results.size(); ++i)
        differs |= !(plan.run.results[i].u_px == by_hand.run.results[i].u_px);
    EXPECT_TRUE(differs);
}

TEST(TrackPipeline, ARegistrationThatKeepsThePlanLeavesTheProvisionalResults) {
    const Case& k = rotated_case();
    PoseRegistration kept_plan;  // as register_setup_pose returns when no pose improves on the plan's
    kept_plan.pose.isocenter_mm = k.geometry.isocenter_mm;
    kept_plan.note = "no pose improves on the plan's";
    const Outcome plain = track(k, nullptr, 0, 128);
    const Outcome late = track(k, &kept_plan, 7, 128);
    EXPECT_EQ(late.run.provisional, 7u);
    EXPECT_EQ(late.run.retracked, 0u);
    expect_same_results(late, plain);
    EXPECT_EQ(late.run.first_result_s, late.run.first_provisional_s);
}

}  // namespace
}  // namespace lt
