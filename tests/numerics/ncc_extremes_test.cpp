// NCC at the numerical extremes, held to an independent two-pass double sum
// (numerics_support.cpp) and to analytic facts (affine invariance, a single position).
// Complements tests/tracking/ncc_test.cpp and tests/gl/gl_ncc_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "numerics/numerics_support.h"
#include "renderer/gl_context.h"
#include "tracking/cpu_backend.h"
#include "tracking/gl_ncc.h"
#include "tracking/ncc.h"

namespace lt {
namespace {

using numerics::crop;
using numerics::ncc_double;
using numerics::textured;

constexpr NccMethod kOurs[] = {NccMethod::Auto, NccMethod::Direct, NccMethod::Fourier};

// Worst |cc - double reference| over the whole map; positions the reference leaves undefined
// (zero variance) must be flagged flat with CC exactly 0.
double worst_vs_double(const ImageF& target, const ImageF& templ, const NccMap& map, int* undefined_wrong = nullptr) {
    double worst = 0.0;
    int wrong = 0;
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x) {
            const double ref = ncc_double(target, templ, map.origin_x + x, map.origin_y + y);
            if (std::isnan(ref)) {
                wrong += !(map.at(x, y) == 0.0 && (map.is_flat(x, y) || map.flat_template));
                continue;
            }
            const double e = std::abs(map.at(x, y) - ref);
            if (!(e <= worst)) worst = e;
        }
    if (undefined_wrong) *undefined_wrong = wrong;
    return worst;
}

ImageF affine(const ImageF& img, float scale, float offset) {
    ImageF o = img;
    for (float& v : o.px) v = scale * v + offset;
    return o;
}

TEST(NccExtremes, NearFlatVarianceOneETwelveAtUnitLevel) {
    // Window variance ~1e-12 on a level of 1: a handful of float ulps of signal. Not flat by
    // the rule (std 1e-6 > 1e-7 x mean), so the CC must be the true one of the stored values.
    const ImageF target = textured(48, 40, 1.0, 1.65e-6, 11);
    const ImageF templ = crop(target, 17, 9, 13, 15);
    double var = 0.0, mean = 0.0;
    for (float v : templ.px) mean += v;
    mean /= double(templ.px.size());
    for (float v : templ.px) var += (v - mean) * (v - mean);
    var /= double(templ.px.size());
    ASSERT_GT(var, 1e-13);
    ASSERT_LT(var, 1e-11);
    for (NccMethod m : kOurs) {
        const NccMap map = ncc_map(target, templ, {}, m);
        ASSERT_FALSE(map.flat_template) << int(m);
        int wrong = 0;
        const double e = worst_vs_double(target, templ, map, &wrong);
        std::printf("[ numerics ] near-flat (variance %.2g) method %d: worst |dCC| %.2g\n", var, int(m), e);
        if (!(e < 1e-9)) ADD_FAILURE() << "method " << int(m) << ": worst |dCC| " << e;
        EXPECT_EQ(wrong, 0);
        const NccPeak p = find_peak(map, 3.0);
        ASSERT_TRUE(p.valid);
        EXPECT_EQ(p.x, 17);
        EXPECT_EQ(p.y, 9);
    }
}

TEST(NccExtremes, TinyZeroMeanSignalIsScaleInvariant) {
    // NCC does not depend on the scale: 1e-6 x (pattern) correlates exactly like the pattern.
    const ImageF big = textured(40, 36, 0.0, 1.0, 12);
    const ImageF tiny = affine(big, 1.0e-6f, 0.0f);
    const ImageF templ_big = crop(big, 5, 7, 11, 9), templ_tiny = crop(tiny, 5, 7, 11, 9);
    for (NccMethod m : kOurs) {
        const NccMap a = ncc_map(big, templ_big, {}, m), b = ncc_map(tiny, templ_tiny, {}, m);
        ASSERT_EQ(a.cc.size(), b.cc.size());
        double worst = 0.0;
        for (std::size_t i = 0; i < a.cc.size(); ++i) worst = std::max(worst, std::abs(a.cc[i] - b.cc[i]));
        // float rounding of 1e-6 x v is ~6e-8 relative: the CCs agree to that order.
        std::printf("[ numerics ] 1e-6 x pattern, method %d: map differs from the unscaled one by %.2g\n", int(m), worst);
        if (!(worst < 1e-6)) ADD_FAILURE() << "method " << int(m) << ": scaled map differs by " << worst;
        EXPECT_EQ(b.flat_windows, 0) << "a tiny but real signal was called flat";
        if (!(worst_vs_double(tiny, templ_tiny, b) < 1e-9)) ADD_FAILURE() << "method " << int(m) << " vs double";
    }
}

TEST(NccExtremes, SixteenBitCountsAt60000WithFlatPatches) {
    // uint16-like counts: 60000 + a few counts of signal (exact integers in float), with a
    // constant patch whose windows are flat. Ours to 1e-9 of the double sum; the flat windows
    // CC 0 with their flag. OpenCV's float matchTemplate is measured for docs/numerics.md.
    ImageF target = textured(64, 56, 0.0, 1.0, 13);
    for (float& v : target.px) v = 60000.0f + std::round(3.0f * v);
    for (int y = 30; y < 56; ++y)
        for (int x = 0; x < 30; ++x) target.at(x, y) = 60002.0f;
    const ImageF templ = crop(target, 36, 6, 14, 12);
    for (NccMethod m : kOurs) {
        const NccMap map = ncc_map(target, templ, {}, m);
        int wrong = 0;
        const double e = worst_vs_double(target, templ, map, &wrong);
        if (!(e < 1e-9)) ADD_FAILURE() << "method " << int(m) << ": worst |dCC| " << e;
        std::printf("[ numerics ] 60000+counts method %d: worst |dCC| %.2g, %d flat windows\n", int(m), e, map.flat_windows);
        EXPECT_EQ(wrong, 0) << "flat windows not reported as CC 0 + flag";
        EXPECT_GT(map.flat_windows, 100);
        const NccPeak p = find_peak(map, 3.0);
        ASSERT_TRUE(p.valid);
        EXPECT_EQ(p.x, 36);
        EXPECT_EQ(p.y, 6);
    }
    // The raw float OpenCV peer on the same data (no mean shift): printed, not asserted.
    const cv::Mat T(target.height, target.width, CV_32F, const_cast<float*>(target.px.data()));
    const cv::Mat W(templ.height, templ.width, CV_32F, const_cast<float*>(templ.px.data()));
    cv::Mat res;
    cv::matchTemplate(T, W, res, cv::TM_CCOEFF_NORMED);
    double worst = 0.0, on_flat = 0.0;
    for (int y = 0; y < res.rows; ++y)
        for (int x = 0; x < res.cols; ++x) {
            const double ref = ncc_double(target, templ, x, y);
            if (std::isnan(ref))
                on_flat = std::max(on_flat, std::abs(double(res.at<float>(y, x))));
            else
                worst = std::max(worst, std::abs(res.at<float>(y, x) - ref));
        }
    std::printf("[ numerics ] 60000+counts: OpenCV raw float worst |dCC| %.3g, max |CC| on flat windows %.3g\n", worst,
                on_flat);
}

TEST(NccExtremes, TemplateAsLargeAsTheTarget) {
    // One position only. Affine copies correlate exactly +1 / -1 (analytic); an unrelated
    // image gives the double sum's value.
    const ImageF target = textured(37, 29, 50.0, 4.0, 14);
    const ImageF other = textured(37, 29, -3.0, 0.5, 15);
    struct Case {
        ImageF templ;
        double expect;
    } cases[] = {{affine(target, 2.5f, 100.0f), 1.0}, {affine(target, -2.0f, 7.0f), -1.0},
                 {other, ncc_double(target, other, 0, 0)}};
    for (const Case& c : cases)
        for (NccMethod m : kOurs) {
            const NccMap map = ncc_map(target, c.templ, {}, m);
            ASSERT_EQ(map.width, 1);
            ASSERT_EQ(map.height, 1);
            if (!(std::abs(map.at(0, 0) - c.expect) < 1e-6)) ADD_FAILURE() << "method " << int(m) << ": " << map.at(0, 0) << " vs " << c.expect;
            const NccPeak p = find_peak(map, 2.0);
            ASSERT_TRUE(p.valid);
            EXPECT_EQ(p.x, 0);
            EXPECT_EQ(p.y, 0);
            EXPECT_EQ(p.second_cc, -1.0);  // no other position exists
            if (!(std::isfinite(p.subpixel.x) && std::isfinite(p.subpixel.y))) ADD_FAILURE() << "sub-pixel NaN";
        }
    // One pixel larger than the target: no position, no crash, no peak.
    const ImageF too_big(38, 29, 1.0f);
    const NccMap none = ncc_map(target, too_big);
    EXPECT_TRUE(none.empty());
    EXPECT_FALSE(find_peak(none, 2.0).valid);
}

TEST(NccExtremes, OnePixelTemplateIsFlatNeverNaN) {
    // A 1x1 template has no variance: no correlation, CC 0 with the flag, everywhere.
    const ImageF target = textured(20, 16, 0.0, 1.0, 16);
    const ImageF one(1, 1, 0.25f);
    for (NccMethod m : {NccMethod::Auto, NccMethod::Direct, NccMethod::Fourier, NccMethod::OpenCv}) {
        const NccMap map = ncc_map(target, one, {}, m);
        ASSERT_EQ(map.width, 20);
        ASSERT_EQ(map.height, 16);
        EXPECT_TRUE(map.flat_template) << int(m);
        for (double v : map.cc) ASSERT_EQ(v, 0.0) << int(m);
        const NccPeak p = find_peak(map, 1.0);
        EXPECT_FALSE(p.valid);
        EXPECT_TRUE(p.flat_template);
    }
    // OpenCV's own answer for a flat template (DESIGN.md: "returns 1 everywhere"), printed.
    const cv::Mat T(target.height, target.width, CV_32F, const_cast<float*>(target.px.data()));
    cv::Mat res;
    cv::matchTemplate(T, cv::Mat(5, 5, CV_32F, cv::Scalar(3.0)), res, cv::TM_CCOEFF_NORMED);
    double lo = 0, hi = 0;
    cv::minMaxLoc(res, &lo, &hi);
    std::printf("[ numerics ] OpenCV TM_CCOEFF_NORMED with a flat 5x5 template: CC in [%g, %g]\n", lo, hi);
}

TEST(NccExtremes, GlSearchWithWholeImageAndOnePixelTemplates) {
    GlContext& ctx = numerics::gl();
    GlNcc ncc(ctx);
    const ImageF target = textured(33, 27, 60000.0, 2.0, 17);
    ncc.set_target(target);
    // As large as the target: the one position, CC 1 for an affine copy.
    NccMap map;
    NccPeak p = ncc.search(affine(target, 3.0f, -5.0f), {}, 2.0, GlNccStrategy::Direct, &map);
    ASSERT_EQ(map.width, 1);
    ASSERT_EQ(map.height, 1);
    ASSERT_TRUE(p.valid);
    if (!(std::abs(p.cc - 1.0) < 1e-4)) ADD_FAILURE() << "GL whole-image self match " << p.cc;
    p = ncc.search(affine(target, 3.0f, -5.0f), {}, 2.0, GlNccStrategy::Tiled, &map);
    ASSERT_TRUE(p.valid);
    if (!(std::abs(p.cc - 1.0) < 1e-4)) ADD_FAILURE() << "GL tiled whole-image self match " << p.cc;
    // 1x1: flat template, CC 0, never NaN, on both strategies.
    for (GlNccStrategy s : {GlNccStrategy::Direct, GlNccStrategy::Tiled}) {
        p = ncc.search(ImageF(1, 1, 7.0f), {}, 1.0, s, &map);
        EXPECT_FALSE(p.valid);
        EXPECT_TRUE(p.flat_template);
        EXPECT_EQ(p.cc, 0.0);
        for (double v : map.cc) ASSERT_EQ(v, 0.0);
    }
    ctx.check("numerics GL NCC");
}

TEST(NccExtremes, CpuBackendSearchWholeImageTemplate) {
    // The tracker's entry point with a template as large as the target.
    CpuBackend b;  // searches need no scene
    const ImageF target = textured(25, 21, 10.0, 1.0, 18);
    ImageF map;
    const NccPeak p = b.search_images(affine(target, 0.5f, 1.0f), target, {}, 2.0, &map);
    ASSERT_TRUE(p.valid);
    EXPECT_EQ(p.x, 0);
    EXPECT_EQ(p.y, 0);
    if (!(std::abs(p.cc - 1.0) < 1e-9)) ADD_FAILURE() << p.cc;
    EXPECT_EQ(map.width, 1);
    EXPECT_EQ(map.height, 1);
}

}  // namespace
}  // namespace lt
