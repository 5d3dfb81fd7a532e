// The setup registration (tracking/pose_registration.h) against the simulator's truth: small
// preset series with a known setup error (truth.json "setup_error": how the real patient lies
// off the plan; the estimate must equal it, not its inverse), the plan's own series (identity),
// the realistic variant (another CT scan, breathing anatomy, changed tumour) and frames that
// cannot be read.
//
// Tolerances, from the method's resolution: the fine level has 3.2 mm pixels (2.1 mm at the
// isocentre) and 4.8 x 4.8 x 2.5 mm DRR voxels; a gradient correlation over 12 views of bone
// and body edges resolves a small fraction of that. On series whose only difference is the
// setup error: 0.3 mm per shift, 0.15 deg per rotation (measured up to 0.13 mm, 0.09 deg).
// On the realistic variant the breathing edges bias it: 0.5 mm, 0.3 deg (measured up to
// 0.16 mm, 0.12 deg on seeds 1-4).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/projection_io.h"
#include "support/test_support.h"
#include "tracking/pose_registration.h"

namespace lt {
namespace {

struct Series {
    std::string dir;
    VolumeF ct;
    VolumeU8 label;
    CbctGeometry geometry;
    RigidPose truth;  // identity when truth.json has none
};

Series synth(const std::string& name, const std::string& options) {
    Series s;
    s.dir = test::scratch_dir("pose_reg_" + name + "_" + std::to_string(getpid()));
    const test::RunResult r = test::run_lungtrack("synth --preset small " + options + " --out " + s.dir);
    EXPECT_EQ(r.exit_status, 0) << r.output;
    s.geometry = read_geometry_input(s.dir + "/geometry.json");
    s.ct = read_ct_input(s.dir + "/ct.mha");
    s.label = read_tumor_input(s.dir + "/tumor.mha", "", s.ct);
    s.truth.isocenter_mm = s.geometry.isocenter_mm;
    std::ifstream f(s.dir + "/truth.json");
    if (f) {
        const nlohmann::json t = nlohmann::json::parse(f);
        if (t.contains("setup_error") && t["setup_error"].is_object()) {
            const auto& e = t["setup_error"];
            for (int a = 0; a < 3; ++a) {
                s.truth.shift_mm[a] = e["shift_mm"][a].get<double>();
                s.truth.rotation_deg[a] = e["rotation_deg"][a].get<double>();
            }
            for (int a = 0; a < 3; ++a) EXPECT_NEAR(e["isocenter_mm"][a].get<double>(), s.geometry.isocenter_mm[a], 1e-9);
        }
    }
    return s;
}

PoseRegistration register_series(const Series& s, const ProjectionLoader& load = {}) {
    const ProjectionLoader plain = [&](std::size_t i) { return load_projection(s.geometry, i); };
    return register_setup_pose(s.ct, s.label, s.geometry, s.geometry.projections.size(), load ? load : plain);
}

void expect_pose(const PoseRegistration& r, const RigidPose& truth, double tol_mm, double tol_deg) {
    std::printf("setup pose: shift (%.3f, %.3f, %.3f) mm [truth %.3f, %.3f, %.3f], rotation (%.3f, %.3f, %.3f) deg "
                "[truth %.3f, %.3f, %.3f], cost %.4f -> %.4f, %zu frames, %d DRR sets, %.1f s (CPU %.1f s)\n",
                r.pose.shift_mm.x, r.pose.shift_mm.y, r.pose.shift_mm.z, truth.shift_mm.x, truth.shift_mm.y,
                truth.shift_mm.z, r.pose.rotation_deg.x, r.pose.rotation_deg.y, r.pose.rotation_deg.z,
                truth.rotation_deg.x, truth.rotation_deg.y, truth.rotation_deg.z, r.cost_identity, r.cost_final,
                r.frames.size(), r.evaluations, r.time_s, r.cpu_s);
    for (int a = 0; a < 3; ++a) {
        EXPECT_TRUE(std::abs(r.pose.shift_mm[a] - truth.shift_mm[a]) <= tol_mm) << "shift axis " << a;
        EXPECT_TRUE(std::abs(r.pose.rotation_deg[a] - truth.rotation_deg[a]) <= tol_deg) << "rotation axis " << a;
    }
    EXPECT_TRUE(glm::length(r.pose.isocenter_mm - truth.isocenter_mm) < 1e-9);
}

TEST(PoseRegistration, RecoversAKnownShiftAndRotationNotTheirInverse) {
    const Series s = synth("shift_rot", "--seed 3 --setup-shift-mm 2,-2,-2.8 --setup-rotation-deg 1,-1.5,0.8");
    ASSERT_FALSE(s.truth.is_identity());
    const PoseRegistration r = register_series(s);
    EXPECT_TRUE(r.applied) << r.note;
    EXPECT_TRUE(r.cost_final < r.cost_identity);
    EXPECT_EQ(r.frames.size(), 12u);
    expect_pose(r, s.truth, 0.3, 0.15);
}

TEST(PoseRegistration, ThePlansOwnSeriesGivesIdentity) {
    const Series s = synth("plain", "--seed 1");
    ASSERT_TRUE(s.truth.is_identity());
    expect_pose(register_series(s), s.truth, 0.3, 0.15);
}

TEST(PoseRegistration, RecoversTheRealisticSeed1SetupError) {
    const Series s = synth("realistic1", "--variant realistic --seed 1");
    ASSERT_FALSE(s.truth.is_identity());
    const PoseRegistration r = register_series(s);
    EXPECT_TRUE(r.applied) << r.note;
    expect_pose(r, s.truth, 0.5, 0.3);
}

TEST(PoseRegistration, RecoversTheRealisticSeed2SetupError) {
    const Series s = synth("realistic2", "--variant realistic --seed 2");
    const PoseRegistration r = register_series(s);
    EXPECT_TRUE(r.applied) << r.note;
    expect_pose(r, s.truth, 0.5, 0.3);
}

TEST(PoseRegistration, SkipsUnreadableFramesAndKeepsThePlanWithTooFew) {
    const Series s = synth("missing", "--seed 2 --projections 40 --setup-rotation-deg 0,-1.5,0");
    // Every index but a few is unreadable: the stretches that have one readable frame use it.
    const auto some = [&](std::size_t i) -> ImageF {
        if (i % 5 != 0) throw InputError("proj_" + std::to_string(i), "cannot be read");
        return load_projection(s.geometry, i);
    };
    const PoseRegistration r = register_series(s, some);
    for (std::size_t i : r.frames) EXPECT_EQ(i % 5, 0u) << i;
    EXPECT_EQ(r.frames.size(), 8u);  // 12 stretches of 3-4 frames: 8 hold a multiple of 5
    expect_pose(r, s.truth, 0.3, 0.15);
    // Three readable frames: too few to tell a rotation from a shift in depth; the plan is kept.
    const auto three = [&](std::size_t i) -> ImageF {
        if (i != 0 && i != 10 && i != 20) throw InputError("proj_" + std::to_string(i), "cannot be read");
        return load_projection(s.geometry, i);
    };
    const PoseRegistration t = register_series(s, three);
    EXPECT_FALSE(t.applied);
    EXPECT_TRUE(t.pose.is_identity());
    EXPECT_FALSE(t.note.empty());
}

}  // namespace
}  // namespace lt
