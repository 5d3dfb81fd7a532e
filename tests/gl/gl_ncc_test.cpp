#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "gl/gl_test_env.h"
#include "renderer/drr_cpu.h"
#include "renderer/gl_drr.h"
#include "support/test_support.h"
#include "tracking/gl_ncc.h"
#include "tracking/ncc.h"
#include "core/errors.h"

using namespace lt;

namespace {

using test::textured;

ImageF crop(const ImageF& img, int x0, int y0, int w, int h) {
    ImageF c(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) c.at(x, y) = img.at(x0 + x, y0 + y);
    return c;
}

GlNcc& ncc() {
    static GlNcc n(test::gl());
    return n;
}

// GL map (every strategy, SATs built by `build`) against the CPU map and the direct double reference.
void check_maps(const ImageF& target, const ImageF& templ, const RectI& cand, const char* what,
                SatBuild build = SatBuild::Serial) {
    ncc().set_sat_build(build);
    ncc().set_target(target);
    ncc().set_sat_build(SatBuild::Serial);
    const NccMap cpu = ncc_map(target, templ, cand, NccMethod::Direct);
    for (GlNccStrategy s : {GlNccStrategy::Direct, GlNccStrategy::Tiled, GlNccStrategy::Blend, GlNccStrategy::Fft}) {
        const std::string sname_s = to_string(s) + (build == SatBuild::ParallelScan ? "+scan" : "");
        const char* sname = sname_s.c_str();
        NccMap gpu;
        const NccPeak pk = ncc().search(templ, cand, 3.0, s, &gpu);
        ASSERT_EQ(gpu.width, cpu.width) << what;
        ASSERT_EQ(gpu.height, cpu.height) << what;
        ASSERT_EQ(gpu.origin_x, cpu.origin_x);
        ASSERT_EQ(gpu.origin_y, cpu.origin_y);
        EXPECT_EQ(gpu.flat_template, cpu.flat_template) << what;
        double worst = 0.0, worst_ref = 0.0;
        int flag_mismatch = 0;
        for (int y = 0; y < cpu.height; ++y)
            for (int x = 0; x < cpu.width; ++x) {
                const double d = std::abs(gpu.at(x, y) - cpu.at(x, y));
                if (!(d <= worst)) worst = d;
                if (gpu.is_flat(x, y) != cpu.is_flat(x, y)) ++flag_mismatch;
                if ((x * 7 + y * 3) % 29 == 0) {  // sampled: the reference is slow
                    const double r = ncc_reference(target, templ, cpu.origin_x + x, cpu.origin_y + y);
                    const double dr = std::abs(gpu.at(x, y) - r);
                    if (!(dr <= worst_ref)) worst_ref = dr;
                }
            }
        if (!(worst <= 1e-4)) ADD_FAILURE() << what << " (" << sname << "): max |GL - CPU| " << worst;
        if (!(worst_ref <= 1e-4)) ADD_FAILURE() << what << " (" << sname << "): max |GL - reference| " << worst_ref;
        EXPECT_EQ(flag_mismatch, 0) << what << " (" << sname << ")";
        std::printf("[ GL ] NCC %-28s %-6s max |GL-CPU| %.1e\n", what, sname, worst);

        const NccPeak ref = find_peak(cpu, 3.0);
        EXPECT_EQ(pk.valid, ref.valid) << what;
        EXPECT_EQ(pk.flat_template, ref.flat_template) << what;
        if (ref.valid && pk.valid) {
            EXPECT_EQ(pk.x, ref.x) << what << " " << sname;
            EXPECT_EQ(pk.y, ref.y) << what << " " << sname;
            if (!(std::abs(pk.cc - ref.cc) < 1e-4)) ADD_FAILURE() << what << ": peak cc " << pk.cc << " vs " << ref.cc;
            const double ds = glm::length(pk.subpixel - ref.subpixel);
            if (!(ds < 1e-2)) ADD_FAILURE() << what << ": sub-pixel peak differs by " << ds << " px";
            if (!(std::abs(pk.second_cc - ref.second_cc) < 1e-4))
                ADD_FAILURE() << what << ": second peak " << pk.second_cc << " vs " << ref.second_cc;
            if (ref.second_cc > -1.0) {  // where it is: the tracker searches there again
                EXPECT_EQ(pk.second_x, ref.second_x) << what;
                EXPECT_EQ(pk.second_y, ref.second_y) << what;
            }
        }
    }
}

}  // namespace

// The textbook float32 SAT of raw 16-bit-offset data loses the window variance; ours keeps it.
// Both builds (serial per row, parallel scan); the scan also on an image wider and taller than
// its 256-invocation workgroup, so chunks of several pixels are scanned.
class GlSatBuild : public ::testing::TestWithParam<SatBuild> {};

TEST_P(GlSatBuild, ShiftedDoubleKeepsTinyVarianceAt60000Offset) {
    const bool scan = GetParam() == SatBuild::ParallelScan;
    const ImageF img = textured(scan ? 613 : 96, scan ? 300 : 80, 60000.0, 0.5, 7);
    const int w = 15, h = 15;
    const auto safe = ncc().window_std(img, w, h, SatPrecision::ShiftedDouble, GetParam());
    const auto naive = ncc().window_std(img, w, h, SatPrecision::NaiveFloat32);
    const int cw = img.width - w + 1, ch = img.height - h + 1;
    double worst_safe = 0.0, worst_naive = 0.0;
    for (int y = 0; y < ch; y += 3)
        for (int x = 0; x < cw; x += 3) {
            double m = 0.0;
            for (int t = 0; t < h; ++t)
                for (int u = 0; u < w; ++u) m += img.at(x + u, y + t);
            m /= w * h;
            double v = 0.0;
            for (int t = 0; t < h; ++t)
                for (int u = 0; u < w; ++u) v += (img.at(x + u, y + t) - m) * (img.at(x + u, y + t) - m);
            const double ref = std::sqrt(v / (w * h));
            const std::size_t i = std::size_t(y) * std::size_t(cw) + std::size_t(x);
            const double es = std::abs(safe[i] - ref) / ref, en = std::abs(naive[i] - ref) / ref;
            if (!(es <= worst_safe)) worst_safe = es;
            if (!(en <= worst_naive)) worst_naive = en;
        }
    std::printf("[ GL ] window std at 60000 + 0.5 signal: shifted-double SAT (%s) rel err %.1e, naive float32 SAT %.1e\n",
                scan ? "parallel scan" : "serial", worst_safe, worst_naive);
    if (!(worst_safe < 1e-6)) ADD_FAILURE() << "shifted double SAT: rel error " << worst_safe;
    if (!(worst_naive > 0.1)) ADD_FAILURE() << "naive float32 SAT unexpectedly accurate: " << worst_naive;
}

INSTANTIATE_TEST_SUITE_P(Builds, GlSatBuild, ::testing::Values(SatBuild::Serial, SatBuild::ParallelScan),
                         [](const ::testing::TestParamInfo<SatBuild>& i) {
                             return std::string(i.param == SatBuild::Serial ? "Serial" : "ParallelScan");
                         });

TEST(GlSat, ParallelScanRefusesFloat32) {
    EXPECT_THROW(ncc().window_std(textured(20, 20, 0.0, 1.0, 1), 3, 3, SatPrecision::NaiveFloat32, SatBuild::ParallelScan),
                 UsageError);
}

TEST(GlNcc, MapsMatchCpuWithParallelScanSats) {
    const ImageF target = textured(300, 90, 300.0, 120.0, 4);
    check_maps(target, crop(target, 140, 22, 23, 19), RectI{}, "ordinary 23x19, all", SatBuild::ParallelScan);
    const ImageF offset = textured(280, 64, 60000.0, 0.5, 5);
    check_maps(offset, crop(offset, 30, 20, 17, 13), RectI{}, "60000 + tiny signal", SatBuild::ParallelScan);
}

TEST(GlNccStrategy, NamesRoundTrip) {
    for (GlNccStrategy s : {GlNccStrategy::Direct, GlNccStrategy::Tiled, GlNccStrategy::Blend, GlNccStrategy::Fft})
        EXPECT_EQ(parse_gl_ncc_strategy(to_string(s)), s);
    EXPECT_THROW(parse_gl_ncc_strategy("fourier"), UsageError);
}

TEST(GlNcc, MapsMatchCpuOrdinaryImage) {
    const ImageF target = textured(90, 70, 300.0, 120.0, 1);
    check_maps(target, crop(target, 40, 22, 23, 19), RectI{}, "ordinary 23x19, all");
    check_maps(target, crop(target, 10, 30, 7, 5), RectI{5, 20, 40, 30}, "ordinary 7x5, subset");
    check_maps(target, crop(target, 60, 40, 16, 16), RectI{50, -5, 100, 30}, "ordinary 16x16, clipped");
}

TEST(GlNcc, MapsMatchCpuAt60000Offset) {
    const ImageF target = textured(80, 64, 60000.0, 0.5, 2);
    check_maps(target, crop(target, 30, 20, 17, 13), RectI{}, "60000 + tiny signal");
}

TEST(GlNcc, FlatRegionsAndFlatTemplate) {
    ImageF target = textured(72, 60, 1000.0, 10.0, 3);
    for (int y = 10; y < 40; ++y)
        for (int x = 30; x < 70; ++x) target.at(x, y) = 1234.5f;  // flat patch: flat windows
    check_maps(target, crop(target, 5, 35, 11, 9), RectI{}, "flat patch");
    const ImageF flat_t(9, 9, 77.0f);
    check_maps(target, flat_t, RectI{}, "flat template");
    NccMap m;
    ncc().set_target(target);
    const NccPeak p = ncc().search(flat_t, RectI{}, 2.0, GlNccStrategy::Direct, &m);
    EXPECT_TRUE(p.flat_template);
    EXPECT_FALSE(p.valid);
    for (double v : m.cc)
        if (!(v == 0.0)) {
            ADD_FAILURE() << "flat template must give CC 0, got " << v;
            break;
        }
    // Near-constant template: a 1e-9 relative ripple is below float resolution, still flat.
    ImageF near(9, 9, 5000.0f);
    near.at(4, 4) = 5000.0f * (1.0f + 1e-9f);
    EXPECT_TRUE(ncc().search(near, RectI{}, 2.0).flat_template);
}

TEST(GlNcc, FindsShiftedTemplateWithSubpixelPeak) {
    const ImageF target = textured(100, 80, 50.0, 10.0, 4);
    const ImageF templ = crop(target, 57, 31, 21, 21);
    ncc().set_target(target);
    for (GlNccStrategy s : {GlNccStrategy::Direct, GlNccStrategy::Tiled}) {
        const NccPeak p = ncc().search(templ, RectI{40, 20, 30, 25}, 4.0, s);
        ASSERT_TRUE(p.valid);
        EXPECT_EQ(p.x, 57);
        EXPECT_EQ(p.y, 31);
        if (!(p.cc > 0.99999)) ADD_FAILURE() << "exact match cc " << p.cc;
        if (!(glm::length(p.subpixel - glm::dvec2(57, 31)) < 0.05)) ADD_FAILURE() << "sub-pixel peak off";
        EXPECT_LT(p.second_cc, p.cc);
    }
    // Template larger than the target: no position.
    EXPECT_FALSE(ncc().search(ImageF(120, 10, 1.0f), RectI{}, 1.0).valid);
}

// The DRR stays on the GPU and becomes the NCC target without a round trip; same answers as
// uploading the read-back image.
TEST(GlNcc, TargetStraightFromGpuDrrEqualsUploadedImage) {
    GlContext& ctx = test::gl();
    GridGeometry g;
    g.size = {32, 32, 32};
    g.spacing_mm = glm::dvec3(4.0);
    g.origin_mm = glm::dvec3(-62.0);
    VolumeF mu(g, 0.0f);
    for (int k = 4; k < 28; ++k)
        for (int j = 6; j < 26; ++j)
            for (int i = 3; i < 29; ++i) mu.at(i, j, k) = 0.01f + 0.001f * float((i * 7 + j * 3 + k) % 11);
    const MuVolume vol = make_mu_volume(std::move(mu));
    GlVolume gv(vol);
    GlDrr drr(ctx);
    CbctGeometry geo;
    geo.detector = DetectorSpec{96, 80, 3.2, 3.2};
    const ViewGeometry view = ViewGeometry::make(geo, 30.0);
    GlRaymarchOptions o;
    const ImageF img = drr.raymarch(gv, view, o);
    double mean = 0.0;
    for (float v : img.px) mean += v;
    mean /= double(img.px.size());
    ImageF templ(15, 13);
    for (int y = 0; y < 13; ++y)
        for (int x = 0; x < 15; ++x) templ.at(x, y) = img.at(40 + x, 30 + y);

    GlNcc a(ctx), b(ctx);
    a.set_target(img);
    const GlBuffer& on_gpu = drr.raymarch_to_gpu(gv, view, o);
    b.set_target_gpu(on_gpu, img.width, img.height, mean);
    NccMap ma, mb;
    const NccPeak pa = a.search(templ, RectI{}, 3.0, GlNccStrategy::Direct, &ma);
    const NccPeak pb = b.search(templ, RectI{}, 3.0, GlNccStrategy::Direct, &mb);
    ASSERT_TRUE(pa.valid && pb.valid);
    EXPECT_EQ(pb.x, 40);
    EXPECT_EQ(pb.y, 30);
    EXPECT_EQ(pa.x, pb.x);
    EXPECT_EQ(pa.y, pb.y);
    ASSERT_EQ(ma.cc.size(), mb.cc.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < ma.cc.size(); ++i) worst = std::max(worst, std::abs(ma.cc[i] - mb.cc[i]));
    if (!(worst < 1e-6)) ADD_FAILURE() << "GPU-resident target differs by " << worst;
}
