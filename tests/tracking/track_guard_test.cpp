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
    for (int i = 0; i < 720; ++i) {
        const glm::dvec3 p = mean + glm::dvec3(sd_lat * n(rng), sd_lat * n(rng), sd_si * n(rng));
        const glm::dvec3 s = source_at(0.5 * i);
        EXPECT_EQ(g.model_ready(), i >= o.model_min_rays);  // untimed: the count decides
        g.accept(glm::dvec2(0.0), 0.0, s, p - s);
    }
    const glm::dvec3 em = g.mean_mm(), es = g.sd_mm();
    if (!(glm::length(em - mean) < 0.3)) ADD_FAILURE() << "mean " << em.x << "," << em.y << "," << em.z;
    if (!(std::abs(es.x - sd_lat) < 0.15 && std::abs(es.y - sd_lat) < 0.15)) ADD_FAILURE() << "lateral sd " << es.x;
    if (!(std::abs(es.z - sd_si) < 0.3)) ADD_FAILURE() << "si sd " << es.z;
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

}  // namespace lt
