// Histogram equalisation (rank-based, float), the intensity fit and the subtraction variants.
#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "tracking/intensify.h"

namespace lt {
namespace {

TEST(Intensify, HistogramEqualisationIsRankBasedWithSharedTies) {
    ImageF img(4, 1);
    img.px = {3.0f, 1.0f, 2.0f, 2.0f};
    const ImageF h = histogram_equalize(img);
    EXPECT_FLOAT_EQ(h.px[0], 0.875f);  // rank 3 of 4 -> 3.5/4
    EXPECT_FLOAT_EQ(h.px[1], 0.125f);
    EXPECT_FLOAT_EQ(h.px[2], 0.5f);    // ranks 1 and 2 share 1.5 -> 2/4
    EXPECT_FLOAT_EQ(h.px[3], 0.5f);
}

TEST(Intensify, HistogramEqualisationIgnoresIncreasingMaps) {
    // A 60000 offset with tiny steps equalises exactly like the unshifted image (no 8-bit binning).
    ImageF a(16, 16), b(16, 16);
    for (int i = 0; i < 256; ++i) {
        const double v = std::sin(0.37 * i) + 0.01 * i;
        a.px[i] = float(v);
        b.px[i] = float(60000.0 + 0.25 * std::round(8.0 * v) * 0.5 + 0.0);
    }
    const ImageF ha = histogram_equalize(a);
    ImageF c(16, 16);
    for (int i = 0; i < 256; ++i) c.px[i] = float(std::exp(2.0 * a.px[i]));  // increasing, nonlinear
    const ImageF hc = histogram_equalize(c);
    for (int i = 0; i < 256; ++i) ASSERT_EQ(ha.px[i], hc.px[i]);
    const ImageF hb = histogram_equalize(b);
    float lo = 1, hi = 0;
    for (float v : hb.px) lo = std::min(lo, v), hi = std::max(hi, v);
    EXPECT_GT(hi - lo, 0.9f);  // spread over (0, 1) despite the offset
}

TEST(Intensify, FitRecoversGainAndOffsetOutsideTheTumourBox) {
    ImageF drr(40, 30), proj(40, 30);
    const RectI box{12, 8, 10, 9};
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            const double d = std::sin(0.2 * x) * std::cos(0.15 * y) + 0.02 * x;
            drr.at(x, y) = float(d);
            const bool in_box = x >= box.x && x < box.x + box.w && y >= box.y && y < box.y + box.h;
            proj.at(x, y) = float(2.5 * d - 0.7 + (in_box ? 0.3 : 0.0));  // tumour only in the X-ray
        }
    const IntensityFit f = fit_intensity(drr, proj, box);
    ASSERT_TRUE(f.ok);
    if (!(std::abs(f.a - 2.5) < 1e-5 && std::abs(f.b + 0.7) < 1e-5)) ADD_FAILURE() << f.a << " " << f.b;
    // Fit-subtract leaves exactly the tumour; histeq-subtract, its ranks.
    const ImageF r = intensify(proj, drr, Intensification::FitSubtract, box);
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            const bool in_box = x >= box.x && x < box.x + box.w && y >= box.y && y < box.y + box.h;
            if (!(std::abs(r.at(x, y) - (in_box ? 0.3 : 0.0)) < 1e-4)) ADD_FAILURE() << x << "," << y << " " << r.at(x, y);
        }
    // Without the exclusion the tumour leaks into the fit.
    const IntensityFit g = fit_intensity(drr, proj);
    EXPECT_GT(std::abs(g.b + 0.7), 1e-3);
}

TEST(Intensify, FlatDrrGivesOnlyAnOffset) {
    ImageF drr(8, 8, 5.0f), proj(8, 8);
    for (int i = 0; i < 64; ++i) proj.px[i] = float(i);
    const IntensityFit f = fit_intensity(drr, proj);
    EXPECT_FALSE(f.ok);
    EXPECT_EQ(f.a, 0.0);
    if (!(std::abs(f.b - 31.5) < 1e-9)) ADD_FAILURE() << f.b;
    for (Intensification v : {Intensification::HisteqSubtract, Intensification::FitSubtract, Intensification::FitHisteq})
        for (float x : intensify(proj, drr, v).px) ASSERT_TRUE(std::isfinite(x));
}

TEST(Intensify, VariantNamesRoundTripAndUnknownIsAUsageError) {
    for (Intensification v : {Intensification::HisteqSubtract, Intensification::FitSubtract, Intensification::FitHisteq})
        EXPECT_EQ(parse_intensification(to_string(v)), v);
    EXPECT_THROW(parse_intensification("subtract"), UsageError);
}

}  // namespace
}  // namespace lt
