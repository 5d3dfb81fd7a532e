#include <gtest/gtest.h>

#include <cmath>

#include "app/bench/stats.h"

namespace lt::bench {
namespace {

TEST(BenchStats, QuartilesOfKnownSample) {
    const Timing t = summarize({5, 1, 4, 2, 3});
    EXPECT_EQ(t.runs, 5);
    EXPECT_DOUBLE_EQ(t.median_s, 3.0);
    EXPECT_DOUBLE_EQ(t.q1_s, 2.0);
    EXPECT_DOUBLE_EQ(t.q3_s, 4.0);
    EXPECT_DOUBLE_EQ(t.min_s, 1.0);
    EXPECT_DOUBLE_EQ(t.max_s, 5.0);
    EXPECT_DOUBLE_EQ(summarize({1, 2}).median_s, 1.5);
}

TEST(BenchStats, ParetoFrontDropsDominatedAndNaN) {
    // (time, error): b dominates c; d is NaN; a and b trade.
    const auto f = pareto_front({1.0, 2.0, 3.0, NAN, 0.5}, {5.0, 1.0, 2.0, 0.1, 5.0});
    ASSERT_EQ(f.size(), 2u);
    EXPECT_EQ(f[0], 1u);
    EXPECT_EQ(f[1], 4u);
}

}  // namespace
}  // namespace lt::bench
