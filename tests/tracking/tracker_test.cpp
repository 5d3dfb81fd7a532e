// The two-stage tracker's logic on an analytic 2D scene (FakeBackend): known sub-pixel
// shifts, recovery after a miss, motion beyond the search radius, the tumour at the edge,
// flat and empty inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/errors.h"
#include "tracker_rig.h"
#include "tracking/tracker.h"

namespace lt {
namespace {

using test::anatomy;
using test::bump;
using test::error_px;
using test::Frame;
using test::kTumorAmp;
using test::kTumorRadiusPx;
using test::make_projection;
using test::Rig;

TEST(Tracker, BinnedViewPixelCentresLandOnFinePixels) {
    const CbctGeometry g = test::small_geometry(1);
    const ViewGeometry v = ViewGeometry::make(g, 0.0);
    for (int b : {2, 4}) {
        const ViewGeometry cv = binned_view(v, b);
        EXPECT_EQ(cv.cols, 256 / b);
        for (int C : {0, 5, cv.cols - 1}) {
            const glm::dvec3 a = cv.pixel_to_world(C, C), e = v.pixel_to_world(b * C + 0.5 * (b - 1), b * C + 0.5 * (b - 1));
            if (!(glm::length(a - e) < 1e-9)) ADD_FAILURE() << "binning " << b << " pixel " << C;
        }
    }
}

TEST(Tracker, ProjectedBoxContainsTheProjectedLabelCorners) {
    const CbctGeometry g = test::small_geometry(1);
    const Scene s = test::box_scene(glm::dvec3(10, -5, 20), 6);
    for (double a : {0.0, 45.0, 90.0, 200.0}) {
        const ViewGeometry v = ViewGeometry::make(g, a);
        const RectI box = projected_tumor_box(s, v, 0);
        ASSERT_FALSE(box.empty());
        glm::dvec2 c;
        ASSERT_TRUE(v.project(s.tumor_centroid_mm, c));
        EXPECT_TRUE(c.x > box.x && c.x < box.x + box.w && c.y > box.y && c.y < box.y + box.h);
        // a 13-voxel cube at magnification 1.536 on 0.8 mm pixels spans at least 25 px
        EXPECT_GE(box.w, 24);
        EXPECT_LE(box.w, int(13 * std::sqrt(2.0) * 1.536 / 0.8 * 1.1) + 3);
    }
}

TEST(Tracker, KnownSubpixelShiftsAreRecovered) {
    Rig rig(test::small_geometry(12), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g);
    double worst = 0.0;
    for (int i = 0; i < 12; ++i) {
        const Frame f{{0.37 + 0.21 * i, -0.62 + 0.13 * i}, {4.0 * std::sin(0.6 * i) + 0.29, 6.5 * std::cos(0.5 * i) - 0.41}};
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        EXPECT_NE(r.status, TrackStatus::Weak) << i;
        EXPECT_NE(r.status, TrackStatus::NoTumor) << i;
        worst = std::max(worst, error_px(r, rig.c0, f));
        // The tumour is in the projection but not in the tumour-free DRR: it pulls the first
        // match a little; the tumour's own position does not inherit that (second stage).
        const double ea = glm::length(r.anatomy_shift_px - f.anatomy_shift);
        if (!(ea < 0.2)) ADD_FAILURE() << "frame " << i << " anatomy shift error " << ea;
        EXPECT_EQ(r.full_search, i == 0) << i;
    }
    if (!(worst < 0.1)) ADD_FAILURE() << "worst tumour error " << worst << " px";
}

TEST(Tracker, NoisyFramesStayWithinAFractionOfAPixel) {
    Rig rig(test::small_geometry(10, 100.0), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g);
    for (int i = 0; i < 10; ++i) {
        const Frame f{{1.3, -0.4}, {8.0 * std::sin(0.7 * i), 3.0 * std::cos(0.7 * i)}};
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.02, 100 + i));
        const double e = error_px(r, rig.c0, f);
        if (!(e < 0.5)) ADD_FAILURE() << "frame " << i << " error " << e << " status " << int(r.status);
    }
}

TEST(Tracker, RecoversAfterAForcedMiss) {
    Rig rig(test::small_geometry(8), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 1.0);
    for (int i = 0; i < 8; ++i) {
        const Frame f{{2.0 + 0.5 * i, -1.0}, {0.0, 5.0 * std::sin(0.9 * i)}};
        ImageF p = make_projection(rig.g, rig.c0, f, 0.0, 0);
        if (i == 3)  // a garbage frame: no anatomy at all
            for (float& v : p.px) v = float(noise(rng));
        const TrackResult r = tracker.track(i, p);
        if (i == 3) {
            EXPECT_EQ(r.status, TrackStatus::Weak);
            EXPECT_TRUE(r.full_search);
            // Its best guess is no tumour-like peak (or a far too unsure one): rejected, not
            // reported, so that a garbage frame cannot add an arbitrary error (issue #18).
            EXPECT_TRUE(r.rejected);
            EXPECT_FALSE(std::isfinite(r.u_px) || std::isfinite(r.v_px));
            continue;
        }
        if (i == 4) {
            EXPECT_TRUE(r.full_search);
            EXPECT_EQ(r.status, TrackStatus::Recovered);
        }
        if (i > 4) {
            EXPECT_EQ(r.status, TrackStatus::Ok);
        }
        const double e = error_px(r, rig.c0, f);
        if (!(e < 0.1)) ADD_FAILURE() << "frame " << i << " error " << e;
    }
}

TEST(Tracker, MotionLargerThanTheSearchRadiusTriggersRecovery) {
    Rig rig(test::small_geometry(6), glm::dvec3(0.0));
    TrackerOptions o;
    o.search_radius_px = 5;
    Tracker tracker(rig.backend, rig.scene, rig.g, o);
    for (int i = 0; i < 6; ++i) {
        // anatomy jumps by 14 px (> 5) between frames 2 and 3
        const Frame f{i < 3 ? glm::dvec2(0.5, 0.2) : glm::dvec2(14.5, -11.2), {2.0, -3.0}};
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        EXPECT_EQ(r.full_search, i == 0 || i == 3) << i;
        if (i == 3) {
            EXPECT_EQ(r.status, TrackStatus::Recovered);
        }
        const double e = error_px(r, rig.c0, f);
        if (!(e < 0.1)) ADD_FAILURE() << "frame " << i << " error " << e;
    }
}

TEST(Tracker, AFullSearchLooksOnlyWithinTheAnatomyRangeOfThePlan) {
    // The anatomy jumps 14.5 px (7.6 mm at the isocentre) to the side at frame 3: with the full
    // search bounded to 5 mm of the plan the match stops at the bound; with the default 40 mm the
    // jump is found and the frame recovered.
    constexpr double kPxPerMm = 1.536 / 0.8;  // small_geometry: magnification / pixel
    for (const double range_mm : {5.0, 40.0}) {
        Rig rig(test::small_geometry(5), glm::dvec3(0.0));
        TrackerOptions o;
        o.search_radius_px = 5;
        o.full_search_mm = range_mm;
        Tracker tracker(rig.backend, rig.scene, rig.g, o);
        for (int i = 0; i < 5; ++i) {
            const Frame f{i < 3 ? glm::dvec2(0.5, 0.2) : glm::dvec2(14.5, 0.2), {2.0, -3.0}};
            const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
            const double bound_px = std::ceil(range_mm * kPxPerMm) + 1.0;  // + the sub-pixel fit
            const bool within = std::abs(r.anatomy_shift_px.x) <= bound_px && std::abs(r.anatomy_shift_px.y) <= bound_px;
            if (r.full_search && !within) {
                ADD_FAILURE() << range_mm << " mm, frame " << i << ": full search matched at " << r.anatomy_shift_px.x << ", "
                              << r.anatomy_shift_px.y << " px";
            }
            if (i != 3) continue;
            EXPECT_TRUE(r.full_search) << range_mm;
            if (range_mm < 10.0) {
                // The match ends on the bound, short of the jump: the search did not look farther.
                EXPECT_TRUE(r.anatomy_shift_px.x >= bound_px - 2.0 && r.anatomy_shift_px.x < 14.5 - 2.0) << r.anatomy_shift_px.x;
            } else {
                EXPECT_EQ(r.status, TrackStatus::Recovered);
                const double e = error_px(r, rig.c0, f);
                EXPECT_TRUE(e < 0.1) << "40 mm: error " << e << " px";
            }
        }
    }
}

TEST(Tracker, TumourDriftBeyondTheMotionMarginIsRejectedNotFollowed) {
    // Motion room ~10 px (5 mm at the isocentre); the tumour drifts 2 px per frame to 18 px
    // below its planned position and back. Within the room it is found; beyond it (issue #18:
    // the allowed region is the planned position plus the margin) no frame is trusted; once
    // it is back the track is trusted again.
    Rig rig(test::small_geometry(20), glm::dvec3(0.0));
    TrackerOptions o;
    o.motion_margin_mm = 5.0;
    o.window_scale = 2.0;
    Tracker tracker(rig.backend, rig.scene, rig.g, o);
    int back_trusted = 0;
    for (int i = 0; i < 20; ++i) {
        const double v = 2.0 * (i <= 9 ? i : 19 - i);
        const Frame f{{0.4, -0.3}, {0.3, v}};
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        const bool trusted = r.status == TrackStatus::Ok || r.status == TrackStatus::Recovered;
        const double room = r.motion_room_px[1];
        ASSERT_GE(room, 8);
        ASSERT_LE(room, 12);
        const double e = error_px(r, rig.c0, f);
        if (v <= room - 2.0 && !(e < 0.15)) ADD_FAILURE() << "frame " << i << " error " << e;
        if (v > room + 1.0) {
            EXPECT_FALSE(trusted) << "frame " << i << " (" << v << " px) is outside the allowed region";
            if (r.rejected) {
                EXPECT_TRUE(std::isnan(r.u_px)) << i;
            }
        }
        if (i >= 15 && trusted && e < 0.15) ++back_trusted;
    }
    EXPECT_EQ(back_trusted, 5) << "trusted again once back";
}

// A matching window four times the tumour box reaches anatomy that moves otherwise than the
// tumour's surroundings (the diaphragm, the heart): here everything more than 40 px from the
// tumour is 8 px lower. The tumour's anatomy shift is taken on the second search's region
// (local_anatomy), so the far anatomy must not carry the tumour with it.
TEST(Tracker, AWindowLargerThanTheTumoursNeighbourhoodTakesTheNeighbourhoodsShift) {
    Rig rig(test::small_geometry(4), glm::dvec3(0.0));
    const glm::dvec2 near_shift(1.3, -0.7), far_shift = near_shift + glm::dvec2(0.0, 8.0);
    const auto projection = [&](glm::dvec2 tumor_shift) {
        ImageF img(rig.g.detector.cols, rig.g.detector.rows);
        for (int r = 0; r < img.height; ++r)
            for (int c = 0; c < img.width; ++c) {
                const bool near = std::abs(c - rig.c0.x) <= 40.0 && std::abs(r - rig.c0.y) <= 40.0;
                const glm::dvec2 a = near ? near_shift : far_shift;
                const double ac = c - a.x, ar = r - a.y;
                img.at(c, r) = float(anatomy(ac, ar) + bump(ac - tumor_shift.x, ar - tumor_shift.y, rig.c0.x, rig.c0.y,
                                                            kTumorRadiusPx, kTumorAmp));
            }
        return img;
    };
    double worst[2] = {0.0, 0.0};
    for (int local = 0; local < 2; ++local) {
        TrackerOptions o;
        o.window_scale = 4.0;
        o.motion_margin_mm = 8.0;  // the region (corridor + box) is about half the window's side
        o.local_anatomy = local == 1;
        Tracker tracker(rig.backend, rig.scene, rig.g, o);
        for (int i = 0; i < 4; ++i) {
            const glm::dvec2 t(2.0 - i, 1.5 * i - 2.0);
            const TrackResult r = tracker.track(i, projection(t));
            ASSERT_GE(r.first.w, 2 * (r.second.w + 2 * r.motion_room_px[0])) << "the window is not larger than the region";
            worst[local] = std::max(worst[local], glm::length(glm::dvec2(r.u_px, r.v_px) - (rig.c0 + near_shift + t)));
        }
    }
    if (!(worst[1] < 0.3)) ADD_FAILURE() << "with the neighbourhood's shift: worst error " << worst[1] << " px";
    // The case is one the window's own shift gets wrong (else this test would not test it).
    if (!(worst[0] > 1.0)) ADD_FAILURE() << "with the window's shift: worst error " << worst[0] << " px";
}

// The lungs' displacement is fitted per frame from starts (breathing_reference.h); where the
// lungs move far (here 16 px along v, beyond half the 20 px period of their texture) while the
// tumour stays, neither zero nor the tumour's own displacement starts the fit in the right
// basin: the previous frame's displacement does, since the lungs move smoothly in time (clinical
// realistic seed 1, frames 518-519: the fit fell from 12.9 px to -0.8 px, the tumour 9 mm off).
TEST(Tracker, TheLungsDisplacementFollowsFromFrameToFrame) {
    Rig rig(test::small_geometry(24), glm::dvec3(0.0));
    const auto lungs = [](double c, double r) {
        // Vessels about 20 px apart along v (local minima of the fit 20 px apart), not periodic.
        return 0.3 * std::sin(2.0 * M_PI * r / 20.0) * (1.0 + 0.6 * std::sin(2.0 * M_PI * r / 130.0 + 1.0)) +
               0.2 * std::sin(2.0 * M_PI * c / 17.0) * std::cos(2.0 * M_PI * r / 23.0);
    };
    rig.backend.breathing = lungs;
    Tracker tracker(rig.backend, rig.scene, rig.g);
    double worst = 0.0;
    for (int i = 0; i < 24; ++i) {
        const double d = std::min(16.0, 1.0 * i);  // the lungs' displacement along v, px
        ImageF img(rig.g.detector.cols, rig.g.detector.rows);
        for (int r = 0; r < img.height; ++r)
            for (int c = 0; c < img.width; ++c)
                img.at(c, r) = float(anatomy(c, r) + lungs(c, r - d) + bump(c, r, rig.c0.x, rig.c0.y, kTumorRadiusPx, kTumorAmp));
        const TrackResult r = tracker.track(i, img);
        // The fit is relative to the anatomy shift (which the lungs pull a little).
        const double e = glm::length(r.breathing_shift_px + r.anatomy_shift_px - glm::dvec2(0.0, d));
        if (d > 0.0) worst = std::max(worst, e);
        if (!(e < 1.0) && d > 0.0) ADD_FAILURE() << "frame " << i << ": lungs at " << d << " px, fitted " << r.breathing_shift_px.x << ", " << r.breathing_shift_px.y
                                                 << " (anatomy " << r.anatomy_shift_px.x << ", " << r.anatomy_shift_px.y << ")";
    }
    if (!(worst < 1.0)) ADD_FAILURE() << "worst " << worst << " px (the fit's basins are 20 px apart)";
}

TEST(Tracker, TumourAtTheImageEdgeUsesAClippedWindow) {
    // One angle (0 deg: u along +x); tumour 57 mm to the right of the isocentre -> column ~18.
    const CbctGeometry g = test::small_geometry(5, 0.0, 0.0);
    Rig rig(g, glm::dvec3(-57.0, 0.0, 0.0));
    ASSERT_LT(rig.c0.x, 25.0);
    TrackerOptions o;
    o.window_scale = 3.0;  // the analytic anatomy is smooth near this edge: a larger window holds structure
    Tracker tracker(rig.backend, rig.scene, rig.g, o);
    for (int i = 0; i < 5; ++i) {
        const Frame f{{0.3, 0.6}, {1.0 + 0.4 * i, 4.0 - 1.5 * i}};
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        EXPECT_EQ(r.window_drr.x, 0) << "window pushed against the left edge";
        EXPECT_TRUE(r.window_drr.contains(r.tumor_box));
        EXPECT_TRUE(RectI({0, 0, 256, 256}).contains(r.first));
        const double e = error_px(r, rig.c0, f);
        if (!(e < 0.15)) ADD_FAILURE() << "frame " << i << " error " << e << " status " << int(r.status);
    }
}

TEST(Tracker, FlatProjectionIsWeakWithFiniteScoresAndNoPosition) {
    Rig rig(test::small_geometry(3), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g);
    for (int i = 0; i < 3; ++i) {
        const TrackResult r = tracker.track(i, ImageF(256, 256, 60000.0f));
        EXPECT_EQ(r.status, TrackStatus::Weak);
        EXPECT_EQ(r.cc_first, 0.0);
        EXPECT_EQ(r.cc_second, 0.0);
        EXPECT_TRUE(std::isnan(r.u_px) && std::isnan(r.v_px));  // not tracked, and saying so
    }
}

TEST(Tracker, EmptyTumourDrrIsReportedNotTracked) {
    Rig rig(test::small_geometry(2), glm::dvec3(0.0), /*amp=*/0.0);
    Tracker tracker(rig.backend, rig.scene, rig.g);
    const TrackResult r = tracker.track(0, make_projection(rig.g, rig.c0, Frame{}, 0.0, 0));
    EXPECT_EQ(r.status, TrackStatus::NoTumor);
    EXPECT_TRUE(std::isnan(r.u_px) && std::isnan(r.v_px));
}

TEST(Tracker, WrongProjectionSizeIsAnInputError) {
    Rig rig(test::small_geometry(2), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g);
    EXPECT_THROW(tracker.track(0, ImageF(255, 256, 1.0f)), InputError);
}

}  // namespace
}  // namespace lt

namespace lt {
namespace {

// A second, identical tumour-like bump inside the motion corridor: the second search cannot
// tell which is the tumour, so the frame is "weak" (flagged for the physicist), not "ok"; the
// same frame without the decoy is "ok", and the frame after the decoy is tracked again.
TEST(Tracker, RivalPeakInTheCorridorMakesTheSecondSearchWeak) {
    Rig rig(test::small_geometry(4), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g);
    const Frame f{{0.3, -0.2}, {1.0, 2.0}};
    const glm::dvec2 decoy_offset(0.0, 36.0);  // clear of the tumour box, inside the corridor
    auto with_decoy = [&](int index) {
        ImageF img = make_projection(rig.g, rig.c0, f, 0.0, 0);
        const glm::dvec2 d = rig.c0 + f.anatomy_shift + f.tumor_shift + decoy_offset;
        for (int r = 0; r < img.height; ++r)
            for (int c = 0; c < img.width; ++c) img.at(c, r) += float(bump(c, r, d.x, d.y, kTumorRadiusPx, kTumorAmp));
        return tracker.track(index, img);
    };
    const TrackResult clean = tracker.track(0, make_projection(rig.g, rig.c0, f, 0.0, 0));
    EXPECT_EQ(clean.status, TrackStatus::Ok);
    EXPECT_FALSE(clean.second_ambiguous);
    const TrackResult rival = with_decoy(1);
    EXPECT_TRUE(rival.second_ambiguous);
    EXPECT_EQ(rival.status, TrackStatus::Weak);
    const TrackResult after = tracker.track(2, make_projection(rig.g, rig.c0, f, 0.0, 0));
    EXPECT_NE(after.status, TrackStatus::Weak);
    const double e = error_px(after, rig.c0, f);
    if (!(e < 0.1)) ADD_FAILURE() << "after the rival frame: error " << e << " px";
}

}  // namespace
}  // namespace lt
