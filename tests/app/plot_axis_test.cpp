// The logic of honest plots (app/plot/axis.h): a scan from 90° down to −270°, written as it
// is or wrapped into [0, 360), keeps its direction and range, and no line crosses a wrap or
// joins frames that are not neighbours in time.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "app/plot/axis.h"

namespace lt::plot {
namespace {

// 90° down to −270° in 1° steps (361 angles), as some scanners write them.
std::vector<double> decreasing_scan() {
    std::vector<double> a;
    for (int i = 0; i <= 360; ++i) a.push_back(90.0 - i);
    return a;
}

}  // namespace

TEST(PlotAxis, DecreasingScanKeepsItsDirectionAndRange) {
    const AngleAxis ax = angle_axis(decreasing_scan());
    EXPECT_EQ(ax.direction, -1);
    EXPECT_DOUBLE_EQ(ax.start_deg, 90.0);
    EXPECT_DOUBLE_EQ(ax.end_deg, -270.0);
    for (std::size_t i = 0; i < ax.unwrapped_deg.size(); ++i) EXPECT_DOUBLE_EQ(ax.unwrapped_deg[i], 90.0 - double(i));
}

TEST(PlotAxis, WrappedAnglesAreUnwrappedAlongTheScan) {
    // The same scan written modulo 360: 90 .. 0, 359 .. 90.
    std::vector<double> wrapped;
    for (double a : decreasing_scan()) wrapped.push_back(std::fmod(a + 360.0, 360.0));
    ASSERT_DOUBLE_EQ(wrapped[90], 0.0);
    ASSERT_DOUBLE_EQ(wrapped[91], 359.0);
    const AngleAxis ax = angle_axis(wrapped);
    EXPECT_EQ(ax.direction, -1);
    EXPECT_DOUBLE_EQ(ax.start_deg, 90.0);
    EXPECT_DOUBLE_EQ(ax.end_deg, -270.0);
    for (std::size_t i = 1; i < ax.unwrapped_deg.size(); ++i) EXPECT_DOUBLE_EQ(ax.unwrapped_deg[i] - ax.unwrapped_deg[i - 1], -1.0);
    // An increasing scan across 360 → 0 goes on upwards.
    const AngleAxis up = angle_axis({350, 355, 0, 5});
    EXPECT_EQ(up.direction, +1);
    EXPECT_DOUBLE_EQ(up.start_deg, 350.0);
    EXPECT_DOUBLE_EQ(up.end_deg, 365.0);
}

TEST(PlotAxis, NoLineAcrossAWrapOrAGapInTime) {
    std::vector<double> wrapped;
    for (double a : decreasing_scan()) wrapped.push_back(std::fmod(a + 360.0, 360.0));
    const std::vector<double> y(wrapped.size(), 1.0);
    std::vector<int> frame(wrapped.size());
    for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = int(i);
    // Raw wrapped angles: the 0 → 359 jump breaks the line.
    auto b = segment_breaks(wrapped, y, frame, 90.0);
    EXPECT_TRUE(b[0]);
    EXPECT_TRUE(b[91]);
    std::size_t breaks = 0;
    for (bool x : b) breaks += x;
    EXPECT_EQ(breaks, 2u);
    // Unwrapped: one line, until frames stop being neighbours (frame 200 missing).
    const AngleAxis ax = angle_axis(wrapped);
    frame.erase(frame.begin() + 200);
    std::vector<double> x = ax.unwrapped_deg, yy = y;
    x.erase(x.begin() + 200), yy.erase(yy.begin() + 200);
    const auto runs = segment_runs(x, yy, frame, 90.0);
    ASSERT_EQ(runs.size(), 2u);
    EXPECT_EQ(runs[0].end, 200u);
    EXPECT_EQ(runs[1].begin, 200u);
    // A NaN (untracked frame) is a gap, and isolated points are runs of one.
    const auto r2 = segment_runs({0, 1, 2, 3, 4}, {1, NAN, 1, NAN, 1}, {});
    ASSERT_EQ(r2.size(), 3u);
    EXPECT_EQ(r2[1].begin, 2u);
    EXPECT_EQ(r2[1].end, 3u);
}

TEST(PlotAxis, NiceTicksAndLabels) {
    double step = 0;
    const auto t = nice_ticks(90, -270, 8, &step);
    EXPECT_DOUBLE_EQ(step, 50.0);
    ASSERT_FALSE(t.empty());
    EXPECT_DOUBLE_EQ(t.front(), -250.0);
    EXPECT_DOUBLE_EQ(t.back(), 50.0);
    for (double v : t) EXPECT_TRUE(v >= -270 && v <= 90);
    EXPECT_EQ(tick_label(-250, 50), "-250");
    EXPECT_EQ(tick_label(0.5, 0.25), "0.50");
    EXPECT_EQ(tick_label(1e-17, 0.2), "0.0");
    EXPECT_TRUE(nice_ticks(NAN, 1).empty());
    const std::vector<double> v{NAN, 2, 4};
    const Range r = finite_range({&v}, 0.5, 0.0);
    EXPECT_DOUBLE_EQ(r.lo, 1.0);
    EXPECT_DOUBLE_EQ(r.hi, 5.0);
}

}  // namespace lt::plot
