// The tracker's image operations on the GPU (tracking/gl_image_ops.h) against the CPU reference
// (tracking/image_ops.h, intensify.h) on textured images with a 16-bit-like offset, with and
// without an excluded box: the per-pixel passes to float rounding, the sums to 1e-9 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gl/gl_test_env.h"
#include "renderer/gl_context.h"
#include "support/test_support.h"
#include "tracking/gl_image_ops.h"
#include "tracking/image_ops.h"
#include "tracking/intensify.h"

using namespace lt;

namespace {

using test::textured;

GlBuffer up(const ImageF& img) { return make_buffer(img.px.size() * sizeof(float), img.px.data()); }

ImageF down(const GlBuffer& b, int w, int h) {
    ImageF out(w, h);
    read_buffer(b, 0, out.px.size() * sizeof(float), out.px.data());
    return out;
}

// Largest |a - b| relative to max(1, |b|) per pixel.
double max_rel_diff(const ImageF& a, const ImageF& b) {
    double m = 0.0;
    for (std::size_t i = 0; i < b.px.size(); ++i) {
        const double d = std::abs(double(a.px[i]) - double(b.px[i])) / std::max(1.0, std::abs(double(b.px[i])));
        if (!(d <= m)) m = d;
    }
    return m;
}

void expect_close(double gpu, double cpu, double rel, const std::string& what) {
    if (!(std::abs(gpu - cpu) <= rel * std::max(1.0, std::abs(cpu)))) ADD_FAILURE() << what << ": GL " << gpu << " vs CPU " << cpu;
}

GlImageOps& ops() {
    static GlImageOps o(test::gl());
    return o;
}

// Buffers need the context: make it (and the passes) before any upload.
struct Ready {
    Ready() { ops(); }
};

}  // namespace

TEST(GlImageOps, CropBilinearAndDownsampleEqualCpu) {
    Ready ready;
    const ImageF img = textured(41, 33, 30000.0, 50.0, 3);
    const GlBuffer src = up(img);
    // Inside, sub-pixel; across every edge (clamped); integer (a plain crop).
    const struct { double x0, y0; int w, h; } cases[] = {{3.25, 4.75, 20, 17}, {-2.6, -1.3, 45, 36}, {5.0, 7.0, 9, 8}};
    for (const auto& c : cases) {
        const GlBuffer dst = make_buffer(std::size_t(c.w) * c.h * sizeof(float));
        ops().crop_bilinear(src, img.width, img.height, c.x0, c.y0, c.w, c.h, dst);
        const double d = max_rel_diff(down(dst, c.w, c.h), crop_bilinear(img, c.x0, c.y0, c.w, c.h));
        if (!(d <= 1e-7)) ADD_FAILURE() << "crop at " << c.x0 << "," << c.y0 << ": rel diff " << d;
    }
    const GlBuffer half = make_buffer(20 * 16 * sizeof(float));
    ops().downsample2(src, img.width, img.height, half);
    const double d = max_rel_diff(down(half, 20, 16), downsample2(img));
    if (!(d <= 1e-7)) ADD_FAILURE() << "downsample: rel diff " << d;
}

TEST(GlImageOps, SumsEqualCpu) {
    Ready ready;
    const ImageF a = textured(37, 29, 20000.0, 40.0, 5), b = textured(37, 29, 1000.0, 7.0, 6);
    const GlBuffer ga = up(a), gb = up(b);
    const CentroidSums cc = centroid_sums(a), cg = ops().centroid_sums(ga, a.width, a.height);
    expect_close(cg.sum, cc.sum, 1e-12, "centroid sum");
    expect_close(cg.sx, cc.sx, 1e-12, "centroid sx");
    expect_close(cg.sy, cc.sy, 1e-12, "centroid sy");

    for (const RectI r : {RectI{0, 0, 37, 29}, RectI{4, 3, 20, 11}, RectI{30, 20, 20, 20}}) {
        const StructureSums sc = structure_sums(a, r), sg = ops().structure_sums(ga, a.width, a.height, r);
        expect_close(sg.n, sc.n, 0.0, "structure n");
        expect_close(sg.sxx, sc.sxx, 1e-10, "structure sxx");
        expect_close(sg.sxy, sc.sxy, 1e-10, "structure sxy");
        expect_close(sg.syy, sc.syy, 1e-10, "structure syy");
    }

    for (const RectI ex : {RectI{}, RectI{10, 8, 9, 7}}) {
        const IntensitySums ic = intensity_sums(a, b, ex), ig = ops().intensity_sums(ga, gb, a.width, a.height, ex);
        EXPECT_EQ(ig.flat, ic.flat);
        expect_close(ig.n, ic.n, 0.0, "intensity n");
        expect_close(ig.mean, ic.mean, 1e-12, "intensity mean");
        expect_close(ig.sd, ic.sd, 1e-10, "intensity sd");
        for (int i = 0; i < 5; ++i) {
            expect_close(ig.B[i], ic.B[i], 1e-10, "B" + std::to_string(i));
            for (int j = 0; j < 5; ++j) expect_close(ig.A[i][j], ic.A[i][j], 1e-10, "A" + std::to_string(i) + std::to_string(j));
        }
        // The model they give, and the subtraction with it.
        const IntensityModel m = solve_intensity_model(ic);
        ASSERT_TRUE(m.ok);
        const GlBuffer out = make_buffer(a.px.size() * sizeof(float));
        ops().subtract_model(gb, ga, a.width, a.height, m, out);
        const double d = max_rel_diff(down(out, a.width, a.height), subtract_model(b, a, m));
        if (!(d <= 1e-6)) ADD_FAILURE() << "subtract_model: rel diff " << d;

        const ImageF big = textured(39, 31, 1000.0, 7.0, 8);
        const AlignmentSums ac = alignment_sums(big, a, m, ex),
                            ag = ops().alignment_sums(up(big), ga, a.width, a.height, m, ex);
        expect_close(ag.hxx, ac.hxx, 1e-10, "alignment hxx");
        expect_close(ag.hxy, ac.hxy, 1e-9, "alignment hxy");
        expect_close(ag.hyy, ac.hyy, 1e-10, "alignment hyy");
        expect_close(ag.bx, ac.bx, 1e-9, "alignment bx");
        expect_close(ag.by, ac.by, 1e-9, "alignment by");
    }
}

TEST(GlImageOps, FlatDrrGivesFlatSumsAndHisteqEqualsCpu) {
    Ready ready;
    const ImageF flat(12, 9, 500.0f), p = textured(12, 9, 10.0, 1.0, 9);
    const IntensitySums s = ops().intensity_sums(up(flat), up(p), 12, 9, {});
    EXPECT_TRUE(s.flat);
    const IntensityFit f = solve_intensity_fit(s), fc = fit_intensity(flat, p);
    EXPECT_FALSE(f.ok);
    expect_close(f.b, fc.b, 1e-12, "flat: offset");

    const ImageF img = textured(33, 21, 60000.0, 2.0, 4);
    const GlBuffer out = make_buffer(img.px.size() * sizeof(float));
    ops().histogram_equalize(up(img), int(img.px.size()), out);
    const double d = max_rel_diff(down(out, img.width, img.height), histogram_equalize(img));
    if (!(d <= 1e-7)) ADD_FAILURE() << "histeq: rel diff " << d;
    test::gl().check("GL image ops tests");
}
