// Scoring at the isocentre: hand-computed distances and percentiles.
#include <gtest/gtest.h>

#include <cmath>

#include "tracking/metrics.h"

namespace lt {
namespace {

TEST(Metrics, ErrorIsDetectorDistanceScaledToTheIsocentre) {
    CbctGeometry g;
    g.sad_mm = 1000.0;
    g.sid_mm = 1500.0;
    g.detector = DetectorSpec{512, 512, 0.8, 0.6};
    // 3 px along u (2.4 mm) and 4 px along v (2.4 mm): hypot = 3.3941 mm at the detector, x 2/3 at iso
    const double e = error_at_iso_mm(g, 13.0, 24.0, 10.0, 20.0);
    if (!(std::abs(e - std::hypot(2.4, 2.4) * 1000.0 / 1500.0) < 1e-12)) ADD_FAILURE() << e;
    EXPECT_TRUE(std::isinf(error_at_iso_mm(g, NAN, 1.0, 0.0, 0.0)));
}

TEST(Metrics, SummaryCountsAndPercentiles) {
    const std::vector<double> e{0.5, 1.0, 1.5, 2.0, 2.5, 3.5, INFINITY, 0.2, 0.1, 0.3};
    const ErrorSummary s = summarize_errors(e);
    EXPECT_EQ(s.scored, 10);
    EXPECT_DOUBLE_EQ(s.within_1mm, 0.5);   // 0.1 0.2 0.3 0.5 1.0
    EXPECT_DOUBLE_EQ(s.within_2mm, 0.7);
    EXPECT_DOUBLE_EQ(s.within_3mm, 0.8);
    EXPECT_DOUBLE_EQ(s.median_mm, 1.25);   // sorted: .1 .2 .3 .5 1 | 1.5 ... -> (1 + 1.5) / 2
    EXPECT_TRUE(std::isinf(s.max_mm));
    EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 95.0), 4.8);
    EXPECT_TRUE(std::isnan(percentile({}, 50.0)));
}

}  // namespace
}  // namespace lt
