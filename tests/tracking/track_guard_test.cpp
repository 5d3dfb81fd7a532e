// TrackGuard's running 3D estimate against known motion: rays from a rotating source through
// points drawn around a known mean (known spreads) give back the mean and the spreads; a ray
// far from them is an outlier; a neighbour's tolerance grows with the time between frames.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tracking/track_guard.h"

namespace lt {
namespace {

constexpr double kSad = 1000.0;

glm::dvec3 source_at(double angle_deg) {
    const double a = angle_deg * M_PI / 180.0;
    return kSad * glm::dvec3(std::sin(a), -std::cos(a), 0.0);
}

TEST(TrackGuard, RaysThroughKnownMotionGiveItsMeanAndSpreads) {
    const glm::dvec3 mean(4.0, -3.0, 12.0);
    const double sd_lat = 1.5, sd_si = 4.0;
    GuardOptions o;
    o.model_history = 2000;
    TrackGuard g(glm::dvec3(0.0), o);
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    const int rays = 720;
    for (int i = 0; i < rays; ++i) {
        // One draw per declarator: a constructor's arguments are evaluated in an unspecified
        // order (gcc right to left, clang left to right), which gave each compiler other points.
        const double dx = n(rng), dy = n(rng), dz = n(rng);
        const glm::dvec3 p = mean + glm::dvec3(sd_lat * dx, sd_lat * dy, sd_si * dz);
        const glm::dvec3 s = source_at(0.5 * i);
        EXPECT_EQ(g.model_ready(), i >= o.model_min_rays);  // untimed: the count decides
        g.accept(glm::dvec2(0.0), 0.0, s, p - s);
    }
    // What the fit can promise is the truth within the sampling error of 720 draws: 4 standard
    // errors. The mean: SI is seen by every ray (SE sd_si/sqrt(720) = 0.15 mm), each lateral
    // axis by half of them on average (SE sd_lat/sqrt(360) = 0.08 mm); a 0.3 mm bound on the 3D
    // distance failed for 5 of 40 seeds. The spreads: the fit leaves out rays beyond 3 spreads,
    // which narrows a Gaussian (chi-square, 2 dof, cut at 9) by a factor 0.974; SE of an SD
    // from n draws is sd/sqrt(2n).
    const glm::dvec3 em = g.mean_mm(), es = g.sd_mm();
    const double se_si = sd_si / std::sqrt(double(rays)), se_lat = sd_lat / std::sqrt(0.5 * rays);
    if (!(std::abs(em.x - mean.x) < 4.0 * se_lat && std::abs(em.y - mean.y) < 4.0 * se_lat &&
          std::abs(em.z - mean.z) < 4.0 * se_si))
        ADD_FAILURE() << "mean " << em.x << "," << em.y << "," << em.z;
    const double trimmed = 0.974, sd_se = 1.0 / std::sqrt(2.0 * rays);
    for (const double lat : {es.x, es.y})
        if (!(std::abs(lat - trimmed * sd_lat) < 4.0 * sd_se * sd_lat)) ADD_FAILURE() << "lateral sd " << lat;
    if (!(std::abs(es.z - trimmed * sd_si) < 4.0 * sd_se * sd_si)) ADD_FAILURE() << "si sd " << es.z;
    // Through the mean: 0 spreads; 10 mm superior of it: 2.5; 10 mm lateral (across the ray): ~6.7.
    const glm::dvec3 s = source_at(37.0), across = glm::normalize(glm::cross(mean - s, glm::dvec3(0, 0, 1)));
    EXPECT_LT(g.model_distance(s, mean - s), 0.2);
    EXPECT_NEAR(g.model_distance(s, mean + glm::dvec3(0, 0, 10) - s), 10.0 / sd_si, 0.3);
    EXPECT_NEAR(g.model_distance(s, mean + 10.0 * across - s), 10.0 / sd_lat, 0.6);
    EXPECT_FALSE(g.agrees_with_model(s, mean + 10.0 * across - s));
    EXPECT_TRUE(g.agrees_with_model(s, mean + glm::dvec3(0, 0, 10) - s));
}

TEST(TrackGuard, TimedModelWaitsForTwoBreathingCyclesAndNeighboursAllowForSpeed) {
    GuardOptions o;  // 10 rays over at least 8 s; neighbours within 5 mm or 40 mm/s
    TrackGuard g(glm::dvec3(0.0), o);
    for (int i = 0; i < 60; ++i) {
        const glm::dvec3 s = source_at(i);
        g.accept(glm::dvec2(0.0), 0.2 * i, s, -s);
        EXPECT_EQ(g.model_ready(), i + 1 >= o.model_min_rays && 0.2 * i >= 8.0 - 1e-9) << i;
    }
    // last trusted at t = 11.8 s, relative position (0, 0); 1 px = 0.5 mm
    EXPECT_TRUE(g.agrees_with_neighbour(glm::dvec2(0.0, 9.0), 11.85, 0.5));    // 4.5 mm
    EXPECT_FALSE(g.agrees_with_neighbour(glm::dvec2(0.0, 11.0), 11.85, 0.5));  // 5.5 mm in 0.05 s
    EXPECT_TRUE(g.agrees_with_neighbour(glm::dvec2(0.0, 11.0), 12.1, 0.5));    // 5.5 mm in 0.3 s (< 12 mm)
    EXPECT_FALSE(g.agrees_with_neighbour(glm::dvec2(0.0, 30.0), 12.1, 0.5));   // 15 mm in 0.3 s
    g.forget_neighbour();
    EXPECT_TRUE(g.agrees_with_neighbour(glm::dvec2(0.0, 100.0), 11.85, 0.5));
}

// A map with a quadratic-topped peak of known height and curvature on a background of known
// mean and spread (white, uniform): the evidence gives them back.
ImageF peak_on_background(int w, int h, glm::ivec2 peak, double c0, double curv, double bg_mean, double bg_sd, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-std::sqrt(3.0) * bg_sd, std::sqrt(3.0) * bg_sd);  // sd = bg_sd
    ImageF m(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double r2 = double(x - peak.x) * (x - peak.x) + double(y - peak.y) * (y - peak.y);
            m.at(x, y) = float(r2 <= 25.0 ? c0 - 0.5 * curv * r2 : bg_mean + u(rng));
        }
    return m;
}

TEST(TrackGuard, PeakEvidenceMeasuresTheBackgroundAndThePeaksCurvature) {
    const glm::ivec2 pk(30, 25);
    const double c0 = 0.9, curv = 0.02, mean = 0.1, sd = 0.05, mm_per_px = 0.5;
    const ImageF m = peak_on_background(61, 51, pk, c0, curv, mean, sd, 7);
    const PeakEvidence e = peak_evidence(m, pk, 5.0, mm_per_px);
    ASSERT_TRUE(e.valid && e.background);
    // (c0 - mean) / sd = 16; the background's sample mean and spread are within a few % of these
    EXPECT_NEAR(e.significance, (c0 - mean) / sd, 0.05 * (c0 - mean) / sd);
    // curvature 2·curv·(2 px)²/(2 px)² / 2 = curv per axis: sd / sqrt(c0 curv) px per axis, u and v in quadrature
    const double expect_mm = std::sqrt(2.0) * sd / std::sqrt(c0 * curv) * mm_per_px;
    EXPECT_NEAR(e.uncertainty_mm, expect_mm, 0.05 * expect_mm);
    // A background twice as loud: half the significance, twice the uncertainty.
    const PeakEvidence loud = peak_evidence(peak_on_background(61, 51, pk, c0, curv, mean, 2 * sd, 7), pk, 5.0, mm_per_px);
    EXPECT_NEAR(loud.significance, 0.5 * e.significance, 0.06 * e.significance);
    EXPECT_NEAR(loud.uncertainty_mm, 2.0 * e.uncertainty_mm, 0.1 * e.uncertainty_mm);
}

TEST(TrackGuard, PeakEvidenceNeedsAPeakInsideItsMapAndABackground) {
    const ImageF m = peak_on_background(41, 41, {20, 20}, 0.9, 0.02, 0.1, 0.05, 3);
    EXPECT_TRUE(peak_evidence(m, {20, 20}, 5.0, 1.0).valid);
    EXPECT_TRUE(peak_evidence(m, {20, 20}, 5.0, 1.0).best);
    // Not the map's best match: a rival elsewhere, or the peak's own top two pixels away.
    ImageF rival = m;
    rival.at(5, 5) = 0.95f;
    EXPECT_FALSE(peak_evidence(rival, {20, 20}, 5.0, 1.0).best);
    EXPECT_FALSE(peak_evidence(m, {22, 20}, 5.0, 1.0).best);
    EXPECT_TRUE(peak_evidence(m, {21, 20}, 5.0, 1.0).best);  // a pixel off: the sub-pixel peak's rounding
    EXPECT_FALSE(peak_evidence(m, {0, 20}, 5.0, 1.0).valid);   // on the map's edge: the peak may lie beyond
    EXPECT_FALSE(peak_evidence(m, {20, 40}, 5.0, 1.0).valid);
    EXPECT_TRUE(peak_evidence(m, {20, 20}, 5.0, 1.0).background);
    const PeakEvidence narrow = peak_evidence(m, {20, 20}, 20.0, 1.0);  // the map is mostly the peak's own disc
    EXPECT_TRUE(narrow.valid);
    EXPECT_FALSE(narrow.background);
    EXPECT_EQ(narrow.uncertainty_mm, 0.0);
    EXPECT_FALSE(peak_evidence(ImageF(), {0, 0}, 5.0, 1.0).valid);
    // A flat background (sd 0) and a flat top give finite numbers, not NaN.
    ImageF flat(21, 21, 0.2f);
    flat.at(10, 10) = 0.9f;
    const PeakEvidence f = peak_evidence(flat, {10, 10}, 3.0, 1.0);
    EXPECT_TRUE(f.valid);
    EXPECT_TRUE(std::isfinite(f.significance) && std::isfinite(f.uncertainty_mm));
    EXPECT_GT(f.significance, 1e3);
}

}  // namespace
TEST(TrackGuard, AScanWithoutAClockBoundsNeighboursByTheLargestStepOnly) {
    GuardOptions o;  // neighbours within 5 mm or 40 mm/s, never more than 25 mm
    TrackGuard g(glm::dvec3(0.0), o);
    const glm::dvec3 s = source_at(0);
    g.accept(glm::dvec2(0.0), 0.0, s, -s);
    // 1 px = 0.5 mm; every time_s is 0: the time between the frames is unknown, not zero
    EXPECT_TRUE(g.agrees_with_neighbour(glm::dvec2(0.0, 40.0), 0.0, 0.5));   // 20 mm
    EXPECT_FALSE(g.agrees_with_neighbour(glm::dvec2(0.0, 60.0), 0.0, 0.5));  // 30 mm > 25 mm
    // with a clock, 20 mm in 0.1 s is too fast
    EXPECT_FALSE(g.agrees_with_neighbour(glm::dvec2(0.0, 40.0), 0.1, 0.5));
}

TEST(TrackGuard, WhatAnUntrustedFrameMayReportStaysWithinABreathingExcursionOfTheLastTrustedOne) {
    GuardOptions o;  // max_step_mm 25
    TrackGuard g(glm::dvec3(0.0), o);
    // nothing trusted yet: from the plan (relative position 0)
    EXPECT_TRUE(g.within_reach(glm::dvec2(0.0, 48.0), 0.5));    // 24 mm
    EXPECT_FALSE(g.within_reach(glm::dvec2(0.0, 52.0), 0.5));   // 26 mm
    const glm::dvec3 s = source_at(0);
    g.accept(glm::dvec2(10.0, 0.0), 0.0, s, -s);
    // 1 px = 0.5 mm, from (10, 0) px
    EXPECT_TRUE(g.within_reach(glm::dvec2(10.0, 48.0), 0.5));    // 24 mm
    EXPECT_FALSE(g.within_reach(glm::dvec2(10.0, 52.0), 0.5));   // 26 mm
    EXPECT_FALSE(g.within_reach(glm::dvec2(-42.0, 0.0), 0.5));   // 26 mm the other way
    g.forget_neighbour();  // a re-acquisition: no neighbour, but the reach stays
    EXPECT_TRUE(g.agrees_with_neighbour(glm::dvec2(10.0, 52.0), 1.0, 0.5));
    EXPECT_FALSE(g.within_reach(glm::dvec2(10.0, 52.0), 0.5));
}

}  // namespace lt
