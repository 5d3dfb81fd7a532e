// The breathing-following reference (tracking/breathing_reference.h) against known shifts: a
// synthetic window whose soft anatomy is moved by a known displacement and whose bone is not.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "renderer/scene.h"
#include "tracking/breathing_reference.h"
#include "tracking/intensify.h"

namespace lt {
namespace {

constexpr int kW = 120, kH = 110;

// Bone: two vertical bars (a spine's edges) and a rib, sharp-edged; it never moves.
double bone_at(double x, double y) {
    double v = 0.0;
    if (x > 14 && x < 30) v += 1.2;
    if (y > 80 && y < 88) v += 0.7;
    return v;
}

// Soft anatomy: vessel-like blobs and a diaphragm-like smooth edge, continuous in x, y.
double soft_at(double x, double y) {
    double v = 0.4 / (1.0 + std::exp(-(y - 0.15 * x - 55.0) / 3.0));
    const double c[4][2] = {{60, 30}, {85, 45}, {45, 70}, {95, 80}};
    for (const auto& q : c) v += 0.5 * std::exp(-((x - q[0]) * (x - q[0]) + (y - q[1]) * (y - q[1])) / (2.0 * 16.0));
    return v;
}

ImageF image_of(double (*f)(double, double), glm::dvec2 shift = glm::dvec2(0.0)) {
    ImageF img(kW, kH);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) img.at(x, y) = float(f(x - shift.x, y - shift.y));
    return img;
}

// The projection: gain, offset and a gradient (the intensity model's job), bone still, soft moved
// by `d`, a tumour in `tumor` that the reference lacks, and a little noise.
ImageF projection(glm::dvec2 d, const RectI& tumor, unsigned seed = 3) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.004);
    ImageF p(kW, kH);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            double v = 1.7 * (bone_at(x, y) + soft_at(x - d.x, y - d.y)) + 0.3 + 0.001 * x + noise(rng);
            if (tumor.contains_point(x, y)) v += 0.6;
            p.at(x, y) = float(v);
        }
    return p;
}

const RectI kRegion{8, 8, kW - 16, kH - 16};
const RectI kTumor{62, 50, 14, 14};

TEST(BreathingReference, AKnownSoftShiftIsMeasuredWithinATenthOfAPixel) {
    const ImageF bone = image_of(bone_at), soft = image_of(soft_at);
    for (const glm::dvec2 truth : {glm::dvec2(1.3, -4.7), glm::dvec2(-0.6, 7.2), glm::dvec2(0.0, 2.5)}) {
        const ImageF proj = projection(truth, kTumor);
        const BreathingShift b = estimate_breathing_shift(proj, bone, soft, kRegion, kTumor, {});
        ASSERT_TRUE(b.ok);
        EXPECT_TRUE(glm::length(b.shift_px - truth) < 0.1) << b.shift_px.x << ", " << b.shift_px.y;
        EXPECT_TRUE(b.cost < 0.2 * b.cost_static);
        // The tracker's form (half resolution, then full) finds the same.
        const BreathingShift m = measure_breathing_shift(proj, bone, soft, kRegion, kTumor, {});
        EXPECT_TRUE(glm::length(m.shift_px - truth) < 0.1) << m.shift_px.x << ", " << m.shift_px.y;
    }
}

TEST(BreathingReference, AStartNearTheTumoursShiftReachesALargeDisplacement) {
    const ImageF bone = image_of(bone_at), soft = image_of(soft_at);
    const glm::dvec2 truth(-2.0, 13.0);
    const ImageF proj = projection(truth, kTumor);
    const BreathingShift b = measure_breathing_shift(proj, bone, soft, kRegion, kTumor, {glm::dvec2(-1.0, 10.0)});
    EXPECT_TRUE(glm::length(b.shift_px - truth) < 0.1) << b.shift_px.x << ", " << b.shift_px.y;
}

TEST(BreathingReference, AStillPatientKeepsTheStaticReference) {
    const ImageF bone = image_of(bone_at), soft = image_of(soft_at);
    const BreathingShift b = estimate_breathing_shift(projection(glm::dvec2(0.0), kTumor), bone, soft, kRegion, kTumor,
                                                      {glm::dvec2(0.0, 6.0)});
    ASSERT_TRUE(b.ok);
    EXPECT_TRUE(glm::length(b.shift_px) < 0.05) << b.shift_px.x << ", " << b.shift_px.y;
}

TEST(BreathingReference, TheShiftedReferenceCancelsTheMovedAnatomyAndLeavesTheTumour) {
    const ImageF bone = image_of(bone_at), soft = image_of(soft_at);
    const glm::dvec2 truth(0.8, 6.0);
    const ImageF proj = projection(truth, kTumor);
    const BreathingShift b = measure_breathing_shift(proj, bone, soft, kRegion, kTumor, {});
    // Residual outside the tumour after the tracker's intensity fit: the static reference leaves
    // the moved blobs' and edge's arcs, the followed one only the noise (sigma 0.004).
    auto rms_outside = [&](const ImageF& ref, double& tumor_mean) {
        const ImageF r = subtract_model(proj, ref, fit_intensity_model(ref, proj, kTumor));
        double s2 = 0.0, n = 0.0, t = 0.0, nt = 0.0;
        for (int y = kRegion.y; y < kRegion.y + kRegion.h; ++y)
            for (int x = kRegion.x; x < kRegion.x + kRegion.w; ++x) {
                if (kTumor.contains_point(x, y)) {
                    t += r.at(x, y);
                    nt += 1.0;
                } else {
                    s2 += double(r.at(x, y)) * r.at(x, y);
                    n += 1.0;
                }
            }
        tumor_mean = t / nt;
        return std::sqrt(s2 / n);
    };
    double t_static = 0.0, t_follow = 0.0;
    const double still = rms_outside(breathing_reference(bone, soft, glm::dvec2(0.0)), t_static);
    const double follow = rms_outside(breathing_reference(bone, soft, b.shift_px), t_follow);
    EXPECT_TRUE(still > 0.05) << still;
    EXPECT_TRUE(follow < 0.006) << follow;
    EXPECT_TRUE(std::abs(t_follow - 0.6) < 0.02) << t_follow;  // the tumour's contrast is what is left
}

TEST(BreathingReference, ZeroShiftIsBonePlusSoftAndAnIntegerShiftMovesOnlyTheSoftPart) {
    const ImageF bone = image_of(bone_at), soft = image_of(soft_at);
    const ImageF r0 = breathing_reference(bone, soft, glm::dvec2(0.0));
    const ImageF r3 = breathing_reference(bone, soft, glm::dvec2(0.0, 3.0));
    for (int y = 3; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            ASSERT_FLOAT_EQ(r0.at(x, y), bone.at(x, y) + soft.at(x, y));
            ASSERT_NEAR(r3.at(x, y), bone.at(x, y) + soft.at(x, y - 3), 1e-5);
        }
}

// The breathing volume: a rib (1000 HU) in lung (-800 HU) beside soft tissue. The bone keeps its
// excess over what surrounds it out of what breathes, so what breathes is lung at the rib, no hole.
TEST(BreathingReference, TheBreathingVolumeIsLessTheBonesExcessOverItsSurroundings) {
    const double mu_w = 0.0193;
    auto mu = [&](double hu) { return float(mu_w * (1.0 + hu / 1000.0)); };
    VolumeF v;
    v.grid.size = {12, 10, 8};
    v.voxels.assign(v.grid.voxel_count(), mu(-800));
    auto at = [&](int i, int j, int k) -> float& { return v.voxels[(std::size_t(k) * 10 + j) * 12 + i]; };
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 10; ++j) {
            at(10, j, k) = at(11, j, k) = mu(40);  // soft tissue: not bone
            at(5, j, k) = at(6, j, k) = mu(1000);  // the rib: a slab two voxels thick, in lung
        }
    const MuVolume tf = make_mu_volume(v);
    const MuVolume breathing = make_breathing_volume(tf, mu_w);
    ASSERT_TRUE(breathing.built());
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 10; ++j)
            for (int i = 0; i < 12; ++i) {
                const std::size_t q = (std::size_t(k) * 10 + j) * 12 + i;
                const float b = breathing.mu.voxels[q];
                const float expect = (i == 5 || i == 6) ? mu(-800) : v.voxels[q];
                ASSERT_NEAR(b, expect, 1e-7) << i << "," << j << "," << k;
            }
}

}  // namespace
}  // namespace lt
