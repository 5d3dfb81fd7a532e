// Fault injection (issue #18): the test backend gives wrong answers for some frames, a decoy
// tumour 30 mm away for the second search or a wrong anatomy match for the first. The tracker
// must never call such a frame ok, and must be back on the tumour within a few frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "tracker_rig.h"

namespace lt {
namespace {

using test::error_px;
using test::Frame;
using test::make_projection;
using test::Rig;

constexpr int kFaultStart = 25, kFrames = kFaultStart + 20 + 10;  // the 3D model speaks after 10 trusted frames
constexpr double kPxPerMm = 1.536 / 0.8;  // small_geometry: magnification / pixel

// Breathing-like motion of the tumour relative to a still anatomy (px): mostly along v (SI).
Frame breathing_frame(int i) {
    const double ph = 2.0 * M_PI * i / 20.0;
    return Frame{{0.4, -0.3}, {1.5 * std::sin(ph), 8.0 * std::pow(std::sin(0.5 * ph), 2)}};
}

bool trusted(const TrackResult& r) { return r.status == TrackStatus::Ok || r.status == TrackStatus::Recovered; }

struct FaultRun {
    int injected_ok = 0;           // injected frames reported ok
    int injected_trusted_wrong = 0;// injected frames trusted (ok or recovered) more than 1 px off
    int clean_untrusted_before = 0;// frames before the fault that were not ok
    int back_after = -1;           // frames after the fault until trusted and right for good
    int trusted_wrong_after = 0;   // trusted frames after the fault more than 1 px off
    int reported_outside = 0;      // frames whose reported position (any status) is outside the allowed region
    double worst_reported_mm = 0.0;// largest error of a reported position (any status), at the isocentre
};

// The allowed region: the planned position plus the motion margin (the rig's anatomy barely
// moves, so relative and absolute agree), with the pixel the coarse-to-fine search may overshoot.
bool outside_allowed(const TrackResult& r, glm::dvec2 c0, double margin_mm) {
    return std::isfinite(r.u_px) && !(glm::length(glm::dvec2(r.u_px, r.v_px) - c0) <= margin_mm * kPxPerMm + 1.5);
}

// `first` / `second`: which search answers wrongly (either or both).
FaultRun run_with_fault(int length, bool first, glm::dvec2 offset_px, double margin_mm, bool second = false) {
    second = second || !first;
    Rig rig(test::small_geometry(kFrames), glm::dvec3(0.0));
    TrackerOptions o;
    o.motion_margin_mm = margin_mm;
    Tracker tracker(rig.backend, rig.scene, rig.g, o);
    FaultRun out;
    int last_bad = kFaultStart + length - 1;
    for (int i = 0; i < kFrames; ++i) {
        const bool inject = i >= kFaultStart && i < kFaultStart + length;
        const std::optional<glm::dvec2> fault = inject ? std::optional<glm::dvec2>(offset_px) : std::nullopt;
        rig.backend.first_fault = first ? fault : std::nullopt;
        rig.backend.second_fault = second ? fault : std::nullopt;
        const Frame f = breathing_frame(i);
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        const double e = error_px(r, rig.c0, f);
        const bool right = trusted(r) && e < 1.0;
        out.reported_outside += outside_allowed(r, rig.c0, margin_mm);
        if (std::isfinite(r.u_px)) out.worst_reported_mm = std::max(out.worst_reported_mm, e / kPxPerMm);
        if (inject) {
            out.injected_ok += r.status == TrackStatus::Ok;
            out.injected_trusted_wrong += trusted(r) && !(e < 1.0);
        } else if (i < kFaultStart) {
            out.clean_untrusted_before += r.status != TrackStatus::Ok;
        } else {
            if (!right) last_bad = i;
            out.trusted_wrong_after += trusted(r) && !(e < 1.0);
        }
    }
    out.back_after = last_bad - (kFaultStart + length - 1);
    return out;
}

void expect_held(const FaultRun& r, const std::string& what) {
    EXPECT_EQ(r.clean_untrusted_before, 0) << what;
    EXPECT_EQ(r.injected_ok, 0) << what << ": an injected frame was reported ok";
    EXPECT_EQ(r.injected_trusted_wrong, 0) << what << ": a wrong injected frame was trusted";
    EXPECT_LE(r.back_after, 4) << what << ": frames after the fault until the track is back";
    EXPECT_EQ(r.trusted_wrong_after, 0) << what;
    EXPECT_EQ(r.reported_outside, 0) << what << ": a reported position outside the allowed region";
}

TEST(TrackerFaults, DecoyOfTheSecondSearch30mmAwayIsNeverOkAndTheTrackReturns) {
    // 30 mm at the isocentre toward inferior: outside the allowed region with the default
    // 20 mm margin, inside it with 40 mm (then the neighbour and the 3D model reject it).
    // Issue #18: the largest error of a reported position (weak and lost ones included) <= 15 mm.
    const glm::dvec2 decoy(0.0, 30.0 * kPxPerMm);
    for (double margin : {20.0, 40.0})
        for (int length : {1, 5, 20}) {
            const std::string what = "second search, margin " + std::to_string(int(margin)) + " mm, " + std::to_string(length) + " frames";
            const FaultRun r = run_with_fault(length, false, decoy, margin);
            expect_held(r, what);
            EXPECT_LE(r.worst_reported_mm, 15.0) << what << ": a reported position that far off";
        }
}

TEST(TrackerFaults, WrongAnatomyMatchOfTheFirstSearchIsNeverOkAndTheTrackReturns) {
    // Wrong matches 15 mm to the side and 30 mm inferior (both beyond the 10 px search radius:
    // the constrained search's answer disagrees with the anatomy's prediction; a full search's
    // answer moves the tumour relative to the anatomy, which the 3D model rejects). A wrong
    // match of a few mm is within what the motion model allows: there the second search,
    // which finds the tumour in the projection itself, bounds the error (not tested here).
    for (const glm::dvec2 off : {glm::dvec2(15.0 * kPxPerMm, 0.0), glm::dvec2(0.0, 30.0 * kPxPerMm)})
        for (int length : {1, 5, 20}) {
            const std::string what = "first search, offset " + std::to_string(int(off.x)) + "," + std::to_string(int(off.y)) +
                                     " px, " + std::to_string(length) + " frames";
            const FaultRun r = run_with_fault(length, true, off, 20.0);
            expect_held(r, what);
            EXPECT_LE(r.worst_reported_mm, 15.0) << what << ": a reported position that far off";
        }
}

// Bounded following in absolute terms: a wrong anatomy match 30 mm inferior whose tumour answer
// moves with it (a look-alike of both), so the tumour relative to the anatomy looks as planned
// and only its own shift from the planned projection (30 mm, beyond the 20 mm margin) betrays it.
// Before the absolute bound such frames were reported 30 mm off.
TEST(TrackerFaults, AWrongAnatomyMatchCarryingTheTumourWithItIsNeverReportedOutsideTheRegion) {
    const glm::dvec2 off(0.0, 30.0 * kPxPerMm);
    for (int length : {1, 5, 20}) {
        const std::string what = "both searches, 30 mm, " + std::to_string(length) + " frames";
        const FaultRun r = run_with_fault(length, true, off, 20.0, true);
        expect_held(r, what);
        EXPECT_LE(r.worst_reported_mm, 15.0) << what << ": a reported position that far off";
    }
}

// Losing the tumour is not losing the anatomy: a decoy of the second search for 5 frames makes
// the tracker re-acquire the tumour from the plan, while the first search's constrained match
// stays right. A full first search here would find a look-alike of the window 5 mm lower (on
// the clinical realistic series full searches found ones 25 mm away), which the guard cannot tell
// from the anatomy; so the re-acquisition keeps the anatomy's constrained search, and its first
// trusted frame says `recovered`. Before, every re-acquisition was a full first search.
TEST(TrackerFaults, ReacquiringTheTumourKeepsTheAnatomysConstrainedSearch) {
    constexpr int kRun = kFaultStart + 5 + 10;
    Rig rig(test::small_geometry(kRun), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g, TrackerOptions{});
    int full_after_start = 0, recovered = 0, first_recovered = -1;
    double worst_anatomy_px = 0.0;
    for (int i = 0; i < kRun; ++i) {
        const bool inject = i >= kFaultStart && i < kFaultStart + 5;
        rig.backend.second_fault = inject ? std::optional<glm::dvec2>(glm::dvec2(0.0, 30.0 * kPxPerMm)) : std::nullopt;
        rig.backend.full_first_fault = i > 0 ? std::optional<glm::dvec2>(glm::dvec2(0.0, 5.0 * kPxPerMm)) : std::nullopt;
        const Frame f = breathing_frame(i);
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        full_after_start += i > 0 && r.full_search;
        worst_anatomy_px = std::max(worst_anatomy_px, glm::length(r.anatomy_shift_px - f.anatomy_shift));
        if (r.status == TrackStatus::Recovered && recovered++ == 0) first_recovered = i;
        if (inject) {
            EXPECT_NE(r.status, TrackStatus::Ok) << "injected frame " << i;
        }
        if (i >= kFaultStart + 5 + 4 && !(trusted(r) && error_px(r, rig.c0, f) < 1.0))
            ADD_FAILURE() << "frame " << i << " after the fault: status " << int(r.status) << ", error " << error_px(r, rig.c0, f);
    }
    EXPECT_EQ(full_after_start, 0) << "a re-acquisition searched the anatomy everywhere";
    if (!(worst_anatomy_px < 0.5)) ADD_FAILURE() << "anatomy shift off by " << worst_anatomy_px << " px";
    EXPECT_EQ(recovered, 1);
    EXPECT_GE(first_recovered, kFaultStart + 5) << "recovered during the fault";
    EXPECT_LE(first_recovered, kFaultStart + 5 + 4) << "the tumour was not re-acquired within 4 frames";
}

// A far look-alike of the window that full first searches keep finding (25 mm away: on the
// clinical realistic series at window scale 3, five full searches in a row found one, the tumour
// never): the tumour is not found beside it, so it must not become the anatomy the constrained
// searches after it look around. Here frames 10-14 are forced to a full first search, every full
// search finds the look-alike, and the constrained searches from frame 15 on must be back on the
// anatomy. Before, a full search started the anatomy's history afresh, the next constrained search
// found nothing near the look-alike, searched fully, found it again, and the track never came back.
TEST(TrackerFaults, AFarLookAlikeOfTheWindowThatTheTumourDoesNotConfirmIsNotFollowed) {
    constexpr int kRun = 30;
    Rig rig(test::small_geometry(kRun), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g, TrackerOptions{});
    int full_after = 0;
    for (int i = 0; i < kRun; ++i) {
        rig.backend.full_first_fault = i >= 10 ? std::optional<glm::dvec2>(glm::dvec2(0.0, 25.0 * kPxPerMm)) : std::nullopt;
        if (i >= 10 && i < 15) tracker.force_full_search();
        const Frame f = breathing_frame(i);
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        if (i >= 10 && i < 15) {
            EXPECT_TRUE(r.full_search) << i;
            EXPECT_FALSE(trusted(r)) << "frame " << i << " beside the look-alike was trusted";
            continue;
        }
        if (i < 15) continue;
        full_after += r.full_search;
        const double ea = glm::length(r.anatomy_shift_px - f.anatomy_shift);
        if (!(ea < 0.5)) ADD_FAILURE() << "frame " << i << ": anatomy shift off by " << ea << " px";
        if (i >= 15 + 4 && !(trusted(r) && error_px(r, rig.c0, f) < 1.0))
            ADD_FAILURE() << "frame " << i << ": status " << int(r.status) << ", error " << error_px(r, rig.c0, f) << " px";
    }
    EXPECT_EQ(full_after, 0) << "full first searches after the forced ones";
}

// An ambiguous first search (two matches about as good, the best one wrong: 8 mm lower, as a
// breathing heart's border drew it on the clinical realistic series) is not where the anatomy is:
// the tumour is then searched for from the anatomy's prediction, so its position stays right,
// while the frame is not trusted. Before, the second search ran at the wrong match.
TEST(TrackerFaults, AnAmbiguousFirstSearchLeavesTheAnatomyAtItsPrediction) {
    constexpr int kRun = 30;
    Rig rig(test::small_geometry(kRun), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g, TrackerOptions{});
    rig.backend.ambiguous_fault = true;
    for (int i = 0; i < kRun; ++i) {
        const bool inject = i >= 10 && i < 15;
        rig.backend.first_fault = inject ? std::optional<glm::dvec2>(glm::dvec2(0.0, 8.0 * kPxPerMm)) : std::nullopt;
        const Frame f = breathing_frame(i);
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        if (inject) {
            EXPECT_FALSE(trusted(r)) << "ambiguous frame " << i << " was trusted";
            const double ea = glm::length(r.anatomy_shift_px - f.anatomy_shift);
            if (!(ea < 0.5)) ADD_FAILURE() << "frame " << i << ": anatomy shift off by " << ea << " px";
            const double e = error_px(r, rig.c0, f);
            if (!(e < 1.0)) ADD_FAILURE() << "frame " << i << ": tumour " << e << " px off";
        } else if (i >= 15 + 4 && !(trusted(r) && error_px(r, rig.c0, f) < 1.0)) {
            ADD_FAILURE() << "frame " << i << ": status " << int(r.status) << ", error " << error_px(r, rig.c0, f) << " px";
        }
    }
}

// A second-search answer that creeps away from the tumour, 0.3 px (0.16 mm) more each frame for
// 30 frames (to 9 px, 4.7 mm): slow enough for the neighbour check (5 mm) and, for most of the
// way, the 3D model. The search's map is the image's (only its answer is wrong), so the answer is
// no longer the map's best match once it is more than a pixel off: the rule promises that no
// frame more than 2 mm off is ok (in fact none more than 1.5 px), and the track is back after.
TEST(TrackerFaults, ASecondSearchAnswerDriftingAwayIsNeverOkBeyondTwoMillimetres) {
    constexpr int kDrift = 30, kRun = kFaultStart + kDrift + 10;
    Rig rig(test::small_geometry(kRun), glm::dvec3(0.0));
    Tracker tracker(rig.backend, rig.scene, rig.g, TrackerOptions{});
    int last_bad = kFaultStart + kDrift - 1, ok_beyond_2mm = 0, ok_during = 0;
    for (int i = 0; i < kRun; ++i) {
        const bool inject = i >= kFaultStart && i < kFaultStart + kDrift;
        const double off_px = inject ? 0.3 * (i - kFaultStart + 1) : 0.0;
        rig.backend.second_fault = inject ? std::optional<glm::dvec2>(glm::dvec2(0.0, off_px)) : std::nullopt;
        const Frame f = breathing_frame(i);
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        const double e = error_px(r, rig.c0, f);
        if (i < kFaultStart) {
            EXPECT_EQ(r.status, TrackStatus::Ok) << "clean frame " << i;
        }
        if (inject && r.status == TrackStatus::Ok) {
            ++ok_during;
            if (!(e <= 2.0 * kPxPerMm)) ++ok_beyond_2mm;
            EXPECT_LE(off_px, 1.5) << "frame " << i << ": an answer " << off_px << " px off was ok";
        }
        if (!inject && i >= kFaultStart && !(trusted(r) && e < 1.0)) last_bad = i;
    }
    EXPECT_EQ(ok_beyond_2mm, 0);
    EXPECT_LE(last_bad - (kFaultStart + kDrift - 1), 4) << "frames after the drift until the track is back";
    EXPECT_LE(ok_during, 5);
}

// Bounded following: the tumour itself moves away from its planned position relative to the
// anatomy, 1 px per frame to 48 px (25 mm at the isocentre), beyond a 10 mm motion margin. The
// tracker follows while it is inside the allowed region; beyond it no frame is trusted (the
// search never looks there), so no trusted position is ever outside the region or far from the
// truth (issue #18: the largest error of a trusted frame <= 15 mm; here <= 1 px).
TEST(TrackerFaults, ATumourLeavingTheAllowedRegionIsNeverTrustedOutsideIt) {
    constexpr int kRun = 60;
    constexpr double kMarginMm = 10.0;
    Rig rig(test::small_geometry(kRun), glm::dvec3(0.0));
    TrackerOptions o;
    o.motion_margin_mm = kMarginMm;
    Tracker tracker(rig.backend, rig.scene, rig.g, o);
    int trusted_inside = 0, trusted_outside = 0;
    double worst_trusted_px = 0.0;
    for (int i = 0; i < kRun; ++i) {
        const Frame f{{0.4, -0.3}, {0.0, std::min(48.0, std::max(0.0, i - 10.0))}};
        const TrackResult r = tracker.track(i, make_projection(rig.g, rig.c0, f, 0.0, 0));
        if (!trusted(r)) continue;
        worst_trusted_px = std::max(worst_trusted_px, error_px(r, rig.c0, f));
        (f.tumor_shift.y * (1.0 / kPxPerMm) <= kMarginMm ? trusted_inside : trusted_outside) += 1;
    }
    EXPECT_GE(trusted_inside, 15);  // followed while inside
    EXPECT_EQ(trusted_outside, 0);
    EXPECT_LE(worst_trusted_px, 1.0);
}

}  // namespace
}  // namespace lt
