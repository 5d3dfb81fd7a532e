// A pose applied to the CT grid (core/rigid_pose.h: origin and direction moved, voxels untouched)
// renders what the moved patient would: checked against the planned volume seen through the
// inversely moved view (the same rays in index space), against a volume voxelised at the moved
// position (the resampled one) and against closed-form chords through the moved ellipsoid, in
// double. A pose of the wrong sign fails the last check by far (the sign conventions break there).
#include <gtest/gtest.h>

#include <cmath>

#include "core/rigid_pose.h"
#include "renderer/drr_cpu.h"
#include "renderer/drr_test_util.h"

namespace lt {
namespace {

using test::centred_grid;
using test::chord_in_ellipsoid;
using test::small_cbct;

constexpr float kMu = 0.02f;
const glm::dvec3 kCentre{6.0, -4.0, 3.0}, kRadii{22.0, 14.0, 11.0};

RigidPose test_pose() {
    RigidPose p;
    p.isocenter_mm = {-5.0, 8.0, -2.0};  // not the volume's centre: the rotation also moves it
    p.rotation_deg = {6.0, -4.0, 9.0};
    p.shift_mm = {3.0, -2.0, 4.0};
    return p;
}

glm::dvec3 to_planned(const RigidPose& p, const glm::dvec3& room) {
    return p.isocenter_mm + glm::transpose(p.rotation()) * (room - p.shift_mm - p.isocenter_mm);
}

// The ellipsoid voxelised on `grid` where `where(p)` maps a world point to the planned frame.
VolumeF ellipsoid(const GridGeometry& grid, const std::function<glm::dvec3(const glm::dvec3&)>& where) {
    const double rmin = std::min({kRadii.x, kRadii.y, kRadii.z});
    return test::voxelise(grid, kMu, [&](const glm::dvec3& p) { return (glm::length((where(p) - kCentre) / kRadii) - 1.0) * rmin; });
}

TEST(PosedGridDrr, EqualsThePlannedVolumeThroughTheInverselyMovedView) {
    const RigidPose pose = test_pose();
    const GridGeometry planned = centred_grid({40, 32, 28}, {1.5, 1.5, 1.25}, {4.0, -3.0, 2.0});
    MuVolume vol = make_mu_volume(ellipsoid(planned, [](const glm::dvec3& p) { return p; }));
    const CbctGeometry g = small_cbct(64, 56, 1.6);
    for (double angle : {0.0, 70.0, 200.0}) {
        SCOPED_TRACE(angle);
        const ViewGeometry view = ViewGeometry::make(g, angle);
        ViewGeometry moved = view;  // the room's view as the planned patient sees it
        moved.source_mm = to_planned(pose, view.source_mm);
        moved.detector_centre_mm = to_planned(pose, view.detector_centre_mm);
        moved.u_axis = glm::transpose(pose.rotation()) * view.u_axis;
        moved.v_axis = glm::transpose(pose.rotation()) * view.v_axis;
        const ImageF b = render_drr_cpu(vol, moved);
        vol.mu.grid = posed_grid(planned, pose);
        const ImageF a = render_drr_cpu(vol, view);
        vol.mu.grid = planned;
        double worst = 0.0, peak = 0.0;
        for (std::size_t i = 0; i < a.px.size(); ++i) {
            worst = std::max(worst, double(std::abs(a.px[i] - b.px[i])));
            peak = std::max(peak, double(b.px[i]));
        }
        EXPECT_GT(peak, 0.5);  // the shadow is on the detector
        EXPECT_TRUE(worst < 1e-5 * peak) << worst;
    }
}

TEST(PosedGridDrr, MatchesTheResampledVolumeAndClosedFormChordsOfTheMovedEllipsoid) {
    const RigidPose pose = test_pose();
    RigidPose inverse_sign = pose;  // the error a sign slip makes
    inverse_sign.rotation_deg = -pose.rotation_deg;
    inverse_sign.shift_mm = -pose.shift_mm;
    const GridGeometry planned = centred_grid({48, 40, 36}, {1.25, 1.25, 1.25}, {4.0, -3.0, 2.0});
    MuVolume posed = make_mu_volume(ellipsoid(planned, [](const glm::dvec3& p) { return p; }));
    posed.mu.grid = posed_grid(planned, pose);
    // Resampled: the moved ellipsoid voxelised on the planned grid (a voxel at room position p
    // holds what the plan has at to_planned(p)).
    const MuVolume resampled = make_mu_volume(ellipsoid(planned, [&](const glm::dvec3& p) { return to_planned(pose, p); }));
    const CbctGeometry g = small_cbct(80, 64, 1.2);
    const double h = 1.25, diag = std::sqrt(3.0) * h, rmin = std::min({kRadii.x, kRadii.y, kRadii.z});
    for (double angle : {0.0, 90.0, 225.0}) {
        SCOPED_TRACE(angle);
        const ViewGeometry view = ViewGeometry::make(g, angle);
        const ImageF a = render_drr_cpu(posed, view), r = render_drr_cpu(resampled, view);
        double err_a = 0.0, err_r = 0.0, err_wrong = 0.0, diff_ar = 0.0;
        int n = 0;
        for (int row = 0; row < view.rows; ++row)
            for (int c = 0; c < view.cols; ++c) {
                const glm::dvec3 s = view.source_mm, d = view.pixel_to_world(c, row);
                // A rigid motion keeps lengths: the chord through the moved ellipsoid is the
                // chord of the ray taken back to the planned frame (double precision).
                const glm::dvec3 sp = to_planned(pose, s), dp = to_planned(pose, d);
                const double want = kMu * chord_in_ellipsoid(sp, dp, kCentre, kRadii);
                const double lo = kMu * chord_in_ellipsoid(sp, dp, kCentre, kRadii * (1.0 - diag / rmin));
                const double hi = kMu * chord_in_ellipsoid(sp, dp, kCentre, kRadii * (1.0 + diag / rmin));
                const double got = a.at(c, row);
                if (!(got >= lo - 1e-6 && got <= hi + 1e-6))
                    ADD_FAILURE() << "pixel " << c << "," << row << ": " << got << " outside [" << lo << ", " << hi << "]";
                const double wrong = kMu * chord_in_ellipsoid(to_planned(inverse_sign, s), to_planned(inverse_sign, d), kCentre, kRadii);
                err_a += std::abs(got - want);
                err_r += std::abs(r.at(c, row) - want);
                err_wrong += std::abs(got - wrong);
                diff_ar += std::abs(got - r.at(c, row));
                n += want > 0.0 || wrong > 0.0;
            }
        ASSERT_GT(n, 500);
        err_a /= n, err_r /= n, err_wrong /= n, diff_ar /= n;
        // Both renders are the moved ellipsoid within voxelisation error: on average under one
        // voxel of chord over every ray that meets it, silhouettes included (measured 0.30-0.58
        // voxel posed, 0.44-0.79 resampled: at 90 deg the rays run along the grid's rows and
        // the staircase of the surface adds up); a wrong-signed pose is more than ten times
        // farther off (measured 25-38x).
        EXPECT_TRUE(err_a < 1.0 * kMu * h) << err_a;
        EXPECT_TRUE(err_r < 1.0 * kMu * h) << err_r;
        EXPECT_TRUE(diff_ar < 1.0 * kMu * h) << diff_ar;
        EXPECT_TRUE(err_wrong > 10.0 * err_a) << err_wrong << " vs " << err_a;
        std::printf("posed grid %.0f deg: mean |posed - chord| %.2e, |resampled - chord| %.2e, wrong sign %.2e\n", angle,
                    err_a, err_r, err_wrong);
    }
}

}  // namespace
}  // namespace lt
