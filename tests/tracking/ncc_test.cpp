// NCC: ours (SAT + direct / Fourier numerator) and OpenCV's matchTemplate held to a direct
// double-precision sum, including the extremes (flat, near-constant, 60000 + tiny signal).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tracking/ncc.h"

namespace lt {
namespace {

ImageF textured(int w, int h, double offset, double amplitude, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    ImageF img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.at(x, y) = float(offset + amplitude * (std::sin(0.21 * x + 0.5) * std::cos(0.13 * y) +
                                                       0.3 * std::sin(0.05 * x * y / 7.0) + 0.2 * noise(rng)));
    return img;
}

ImageF crop(const ImageF& img, int x0, int y0, int w, int h) {
    ImageF out(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) out.at(x, y) = img.at(x0 + x, y0 + y);
    return out;
}

// Every position of every method against the double reference.
void expect_all_methods_match_reference(const ImageF& target, const ImageF& templ, double tol,
                                        double opencv_tol = 1e-6) {
    for (NccMethod m : {NccMethod::Direct, NccMethod::Fourier, NccMethod::OpenCv, NccMethod::Auto}) {
        const NccMap map = ncc_map(target, templ, {}, m);
        ASSERT_EQ(map.width, target.width - templ.width + 1);
        ASSERT_EQ(map.height, target.height - templ.height + 1);
        double worst = 0.0;
        int flag_mismatch = 0;
        for (int y = 0; y < map.height; ++y)
            for (int x = 0; x < map.width; ++x) {
                bool flat = false;
                const double ref = ncc_reference(target, templ, x, y, &flat);
                const double err = std::abs(map.at(x, y) - ref);
                if (!(err <= worst)) worst = err;
                if (flat != (map.is_flat(x, y) || map.flat_template)) ++flag_mismatch;
            }
        const double limit = m == NccMethod::OpenCv ? opencv_tol : tol;
        if (!(worst < limit)) ADD_FAILURE() << "method " << int(m) << ": worst |cc - ref| = " << worst;
        EXPECT_EQ(flag_mismatch, 0) << "method " << int(m);
    }
}

TEST(Ncc, MatchesDoubleReferenceOnTexturedImage) {
    const ImageF target = textured(70, 60, 10.0, 3.0, 1);
    const ImageF templ = crop(textured(70, 60, 10.0, 3.0, 2), 20, 15, 17, 13);
    expect_all_methods_match_reference(target, templ, 1e-6);
}

TEST(Ncc, SixtyThousandOffsetWithTinySignal) {
    // 16-bit-like offset: float keeps ~0.004 resolution at 60000; the signal is ~0.5.
    const ImageF target = textured(64, 64, 60000.0, 0.5, 3);
    const ImageF templ = crop(target, 10, 20, 21, 19);
    expect_all_methods_match_reference(target, templ, 1e-6);
    const NccMap map = ncc_map(target, templ);
    const NccPeak p = find_peak(map, 3.0);
    ASSERT_TRUE(p.valid);
    EXPECT_EQ(p.x, 10);
    EXPECT_EQ(p.y, 20);
    if (!(std::abs(p.cc - 1.0) < 1e-9)) ADD_FAILURE() << "self-match cc " << p.cc;
}

TEST(Ncc, SelfMatchIsOneAndTemplateFoundEverywhereItIsCopied) {
    const ImageF target = textured(90, 80, -5.0, 2.0, 4);
    const ImageF templ = crop(target, 41, 33, 25, 22);
    for (NccMethod m : {NccMethod::Direct, NccMethod::Fourier, NccMethod::OpenCv}) {
        const NccPeak p = find_peak(ncc_map(target, templ, {}, m), 4.0);
        ASSERT_TRUE(p.valid);
        EXPECT_EQ(p.x, 41);
        EXPECT_EQ(p.y, 33);
        if (!(std::abs(p.cc - 1.0) < 1e-6)) ADD_FAILURE() << "method " << int(m) << " cc " << p.cc;
        if (!(p.second_cc < 0.9)) ADD_FAILURE() << "second peak " << p.second_cc;
    }
}

TEST(Ncc, SecondPeakIsWhereTheTemplatesCopyIs) {
    ImageF target = textured(90, 80, 3.0, 1.0, 5);
    const ImageF templ = crop(target, 12, 15, 20, 18);
    for (int y = 0; y < templ.height; ++y)  // an exact copy at (60, 50), a slightly dimmed one
        for (int x = 0; x < templ.width; ++x) target.at(60 + x, 50 + y) = 0.5f * templ.at(x, y) + 1.0f;
    const NccPeak p = find_peak(ncc_map(target, templ), 5.0);
    ASSERT_TRUE(p.valid);
    EXPECT_EQ(p.x, 12);
    EXPECT_EQ(p.y, 15);
    if (!(std::abs(p.second_cc - 1.0) < 1e-6)) ADD_FAILURE() << "copy's cc " << p.second_cc;  // NCC ignores gain and offset
    EXPECT_EQ(p.second_x, 60);
    EXPECT_EQ(p.second_y, 50);
}

// A smooth oriented pattern (tilted NCC peak: the 2D quadratic's cross term matters).
double smooth_pattern(double x, double y) {
    return std::exp(-((x - 30) * (x - 30) + (y - 26) * (y - 26)) / 60.0) + 0.7 * std::sin(0.19 * x + 0.12 * y) +
           0.5 * std::cos(0.07 * x - 0.16 * y + 1.0) + 0.8 * std::exp(-((x - 52) * (x - 52) + 0.3 * (y - 40) * (y - 40)) / 90.0);
}

TEST(Ncc, FractionalShiftsAreRecoveredToFiveHundredthsOfAPixel) {
    ImageF templ(30, 26);
    for (int y = 0; y < templ.height; ++y)
        for (int x = 0; x < templ.width; ++x) templ.at(x, y) = float(smooth_pattern(20 + x, 18 + y));
    double worst = 0.0;
    for (const glm::dvec2 shift : {glm::dvec2(0.0, 0.0), glm::dvec2(0.25, -0.4), glm::dvec2(-0.45, 0.3),
                                   glm::dvec2(3.7, 1.15), glm::dvec2(-2.5, -4.5), glm::dvec2(0.49, 0.49)}) {
        // target = the pattern resampled (exactly, analytically) at a fractional shift
        ImageF target(72, 64);
        for (int y = 0; y < target.height; ++y)
            for (int x = 0; x < target.width; ++x) target.at(x, y) = float(smooth_pattern(x - shift.x, y - shift.y));
        const NccPeak p = find_peak(ncc_map(target, templ), 3.0);
        ASSERT_TRUE(p.valid);
        const double err = glm::length(p.subpixel - (glm::dvec2(20, 18) + shift));
        worst = std::max(worst, err);
        if (!(err < 0.05)) ADD_FAILURE() << "shift " << shift.x << "," << shift.y << " error " << err;
    }
    EXPECT_GT(worst, 0.0);  // sub-pixel estimates are not merely integers
}

TEST(Ncc, FlatTemplateGivesZeroAndFlagNeverOne) {
    const ImageF target = textured(40, 40, 0.0, 1.0, 5);
    const ImageF flat_templ(9, 9, 123.0f);
    for (NccMethod m : {NccMethod::Direct, NccMethod::Fourier, NccMethod::OpenCv}) {
        const NccMap map = ncc_map(target, flat_templ, {}, m);
        EXPECT_TRUE(map.flat_template);
        for (double v : map.cc) ASSERT_EQ(v, 0.0);
        const NccPeak p = find_peak(map, 2.0);
        EXPECT_FALSE(p.valid);
        EXPECT_TRUE(p.flat_template);
        EXPECT_EQ(p.cc, 0.0);
    }
}

TEST(Ncc, ConstantTargetGivesZeroAndFlatWindows) {
    const ImageF target(50, 30, 60000.0f);
    const ImageF templ = crop(textured(50, 30, 0.0, 1.0, 6), 0, 0, 8, 8);
    for (NccMethod m : {NccMethod::Direct, NccMethod::Fourier, NccMethod::OpenCv}) {
        const NccMap map = ncc_map(target, templ, {}, m);
        EXPECT_EQ(map.flat_windows, map.width * map.height);
        for (double v : map.cc) ASSERT_TRUE(v == 0.0);
        EXPECT_FALSE(find_peak(map, 2.0).valid);
    }
}

TEST(Ncc, NearConstantRegionsAreFlaggedTexturedOnesAreNot) {
    // Left half: 1000 with one-ulp wiggles (float rounding, no structure); right half textured.
    ImageF target = textured(60, 40, 1000.0, 1.0, 7);
    const float ulp = std::nextafter(1000.0f, 2000.0f) - 1000.0f;
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 30; ++x) target.at(x, y) = 1000.0f + ((x * 7 + y * 3) % 5 == 0 ? ulp : 0.0f);
    const ImageF templ = crop(target, 35, 10, 10, 10);
    expect_all_methods_match_reference(target, templ, 1e-6);
    const NccMap map = ncc_map(target, templ);
    EXPECT_TRUE(map.is_flat(0, 0));
    EXPECT_EQ(map.at(0, 0), 0.0);
    EXPECT_FALSE(map.is_flat(map.width - 1, 0));
    for (double v : map.cc) ASSERT_TRUE(std::isfinite(v) && v >= -1.0 && v <= 1.0);
}

TEST(Ncc, StepEdgeBetweenOffsetsKeepsPrecision) {
    // 0 next to 60000 + tiny texture: windows on the bright side have variance ~1e-13 of the
    // crop's energy, where plain SAT differences lose their digits. Ours holds 1e-6; OpenCV's
    // float numerator (measured ~1.2e-4 here) cannot, which is why ours is the reference.
    ImageF target = textured(64, 48, 60000.0, 0.5, 8);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 20; ++x) target.at(x, y) = 0.0f;
    const ImageF templ = crop(target, 40, 12, 12, 12);
    expect_all_methods_match_reference(target, templ, 1e-6, 1e-3);
}

TEST(Ncc, CandidatesRectangleIsClippedAndOffset) {
    const ImageF target = textured(80, 70, 2.0, 1.0, 9);
    const ImageF templ = crop(target, 50, 40, 15, 12);
    const NccMap map = ncc_map(target, templ, RectI{45, 35, 100, 100});
    EXPECT_EQ(map.origin_x, 45);
    EXPECT_EQ(map.origin_y, 35);
    EXPECT_EQ(map.width, 80 - 15 + 1 - 45);
    EXPECT_EQ(map.height, 70 - 12 + 1 - 35);
    const NccPeak p = find_peak(map, 3.0);
    EXPECT_EQ(p.x, 50);
    EXPECT_EQ(p.y, 40);
    for (int y = 0; y < map.height; y += 5)
        for (int x = 0; x < map.width; x += 5) {
            const double ref = ncc_reference(target, templ, 45 + x, 35 + y);
            if (!(std::abs(map.at(x, y) - ref) < 1e-9)) ADD_FAILURE() << x << "," << y;
        }
    EXPECT_TRUE(ncc_map(target, templ, RectI{200, 200, 5, 5}).empty());
    EXPECT_TRUE(ncc_map(templ, target).empty());  // template larger than target
}

TEST(Ncc, AnticorrelationIsMinusOne) {
    const ImageF target = textured(40, 40, 0.0, 1.0, 10);
    ImageF templ = crop(target, 5, 6, 12, 12);
    for (float& v : templ.px) v = 7.0f - 2.0f * v;
    const NccMap map = ncc_map(target, templ);
    const double at = map.at(5, 6);
    if (!(std::abs(at + 1.0) < 1e-9)) ADD_FAILURE() << at;
}

}  // namespace
}  // namespace lt
