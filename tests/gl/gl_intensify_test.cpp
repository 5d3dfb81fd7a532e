#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gl/gl_test_env.h"
#include "tracking/gl_intensify.h"
#include "tracking/intensify.h"

using namespace lt;

namespace {

ImageF noisy(int w, int h, double offset, double scale, unsigned seed, int levels = 0) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    ImageF img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double v = std::sin(0.3 * x) + std::cos(0.2 * y) + 0.5 * g(rng);
            if (levels > 0) v = std::round(v * levels) / levels;  // many ties
            img.at(x, y) = float(offset + scale * v);
        }
    return img;
}

double max_abs_diff(const ImageF& a, const ImageF& b) {
    double m = 0.0;
    for (std::size_t i = 0; i < a.px.size(); ++i) {
        const double d = std::abs(double(a.px[i]) - double(b.px[i]));
        if (!(d <= m)) m = d;
    }
    return m;
}

GlIntensify& gi() {
    static GlIntensify g(test::gl());
    return g;
}

}  // namespace

TEST(GlIntensify, HistogramEqualisationEqualsCpuIncludingTies) {
    for (int levels : {0, 3}) {
        const ImageF img = noisy(37, 29, 60000.0, 2.0, 11, levels);
        const ImageF cpu = histogram_equalize(img), gpu = gi().histogram_equalize(img);
        ASSERT_EQ(gpu.px.size(), cpu.px.size());
        const double d = max_abs_diff(gpu, cpu);
        if (!(d < 1e-7)) ADD_FAILURE() << "levels " << levels << ": max |GL - CPU| " << d;
    }
    // Constant image: every pixel ties, rank (n-1)/2 -> 0.5.
    const ImageF flat = gi().histogram_equalize(ImageF(8, 5, 3.0f));
    for (float v : flat.px)
        if (!(v == 0.5f)) {
            ADD_FAILURE() << "constant image equalised to " << v;
            break;
        }
}

TEST(GlIntensify, FitAndSubtractionVariantsEqualCpu) {
    const ImageF drr = noisy(40, 32, 10.0, 3.0, 5);
    ImageF proj = drr;
    std::mt19937 rng(9);
    std::normal_distribution<double> g(0.0, 0.1);
    for (float& v : proj.px) v = float(0.7 * v + 1200.0 + g(rng));
    const RectI box{12, 9, 10, 8};
    const IntensityFit fc = fit_intensity(drr, proj, box), fg = gi().fit_intensity(drr, proj, box);
    EXPECT_TRUE(fg.ok);
    if (!(std::abs(fg.a - fc.a) < 1e-9 * std::abs(fc.a) + 1e-12)) ADD_FAILURE() << "a " << fg.a << " vs " << fc.a;
    if (!(std::abs(fg.b - fc.b) < 1e-9 * std::abs(fc.b) + 1e-12)) ADD_FAILURE() << "b " << fg.b << " vs " << fc.b;
    if (!(std::abs(fg.a - 0.7) < 0.01)) ADD_FAILURE() << "fit slope " << fg.a << ", built with 0.7";
    // The paper's variant equals the CPU's; the linear-fit subtraction equals proj - (a·drr + b)
    // with the CPU's fit, with and without equalising first.
    const double dh = max_abs_diff(gi().histeq_subtract(proj, drr), intensify(proj, drr, Intensification::HisteqSubtract));
    if (!(dh < 1e-6)) ADD_FAILURE() << "histeq-subtract: max |GL - CPU| " << dh;
    for (bool eq : {false, true}) {
        const ImageF p = eq ? histogram_equalize(proj) : proj, d = eq ? histogram_equalize(drr) : drr;
        const IntensityFit f = fit_intensity(d, p, box);
        ImageF ref(p.width, p.height);
        for (std::size_t i = 0; i < ref.px.size(); ++i) ref.px[i] = float(p.px[i] - (f.a * d.px[i] + f.b));
        const double dl = max_abs_diff(gi().subtract_linear_fit(proj, drr, box, eq), ref);
        if (!(dl < 1e-5)) ADD_FAILURE() << "linear-fit subtraction (equalised " << eq << "): max |GL - CPU| " << dl;
    }
    // A flat DRR: only the offset is known.
    const IntensityFit ff = gi().fit_intensity(ImageF(10, 10, 4.0f), ImageF(10, 10, 2.0f));
    EXPECT_FALSE(ff.ok);
    if (!(std::abs(ff.b - 2.0) < 1e-12)) ADD_FAILURE() << "flat DRR offset " << ff.b;
    EXPECT_THROW(gi().subtract_linear_fit(proj, ImageF(3, 3)), std::invalid_argument);
}
