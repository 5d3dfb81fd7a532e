// The simulator's projectors and detector physics against analytic values and against
// the renderer's reference DRR.
#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry.h"
#include "renderer/drr_cpu.h"
#include "sim/acquisition.h"
#include "sim/detector_physics.h"
#include "sim/phantom_shapes.h"
#include "sim/rng.h"
#include "sim/static_projector.h"

using namespace lt;
using namespace lt::sim;

namespace {

CbctGeometry test_geometry(int cols, int rows, double pixel_mm) {
    CbctGeometry g;
    g.detector = DetectorSpec{cols, rows, pixel_mm, pixel_mm};
    ProjectionEntry e;
    e.file = "p.exr";
    g.projections.push_back(e);
    return g;
}

}  // namespace

TEST(SimProjector, UniformBoxGivesItsChordLength) {
    // All voxels mu = 0.02 on [-0.5, n-0.5]·spacing: the support is that box.
    GridGeometry g;
    g.size = {40, 30, 20};
    g.spacing_mm = {2.0, 2.5, 3.0};
    g.origin_mm = {-39.0, -36.25, -28.5};  // box x [-40, 40], y [-37.5, 37.5], z [-30, 30]
    const VolumeF mu(g, 0.02f);
    const StaticProjector p(mu);
    // Midpoint sampling of the trilinear edge ramps: exact when steps align with voxels,
    // else within a small fraction of one voxel's contribution.
    EXPECT_NEAR(p.integrate({-500, 0, 0}, {500, 0, 0}), 0.02 * 80.0, 1e-4);
    EXPECT_NEAR(p.integrate({0, -500, 5}, {0, 500, 5}), 0.02 * 75.0, 0.05 * 0.02 * 2.5);
    // Oblique through two opposite x faces: chord 80 / cos.
    const glm::dvec3 d = glm::normalize(glm::dvec3(1.0, 0.2, 0.1));
    EXPECT_NEAR(p.integrate(-300.0 * d, 300.0 * d), 0.02 * 80.0 / d.x, 2e-3);
    EXPECT_NEAR(p.integrate({-500, 100, 0}, {500, 100, 0}), 0.0, 1e-12);  // misses
}

TEST(SimProjector, AgreesWithTheReferenceDrrOnATexturedVolume) {
    GridGeometry g;
    g.size = {48, 48, 32};
    g.spacing_mm = {3.0, 3.0, 4.0};
    g.origin_mm = -0.5 * glm::dvec3(47 * 3.0, 47 * 3.0, 31 * 4.0);
    VolumeF mu(g, 0.0f);
    paint(mu, *ellipsoid({0, 0, 0}, {60, 45, 55}), [](const glm::dvec3& p) {
        return 0.02 * (1.0 + 0.5 * value_noise(9, p.x, p.y, p.z, 12.0));
    });
    const CbctGeometry geom = test_geometry(64, 48, 4.0);
    for (double angle : {0.0, 33.0, 90.0}) {
        const ViewGeometry view = ViewGeometry::make(geom, angle);
        const ImageF fast = StaticProjector(mu, 0.5).project(view);
        DrrOptions o;
        o.method = DrrMethod::Trilinear;  // the same interpolation model: must agree closely
        o.step_vox = 0.25;
        const ImageF ref = render_drr_cpu(make_mu_volume(mu), view, o);
        o.method = DrrMethod::Exact;      // box voxels (Siddon): differs at silhouettes only
        const ImageF exact = render_drr_cpu(make_mu_volume(mu), view, o);
        double max_err = 0.0, sum_fast = 0.0, sum_exact = 0.0, peak = 0.0;
        for (std::size_t i = 0; i < ref.px.size(); ++i) {
            max_err = std::max(max_err, double(std::abs(fast.px[i] - ref.px[i])));
            sum_fast += fast.px[i];
            sum_exact += exact.px[i];
            peak = std::max(peak, double(ref.px[i]));
        }
        EXPECT_GT(peak, 1.5);
        if (!(max_err < 0.01 * peak)) ADD_FAILURE() << "angle " << angle << ": max |diff| " << max_err << " of " << peak;
        if (!(std::abs(sum_fast - sum_exact) < 0.005 * sum_exact)) ADD_FAILURE() << "sum " << sum_fast << " vs " << sum_exact;
    }
}

TEST(SimProjector, DownsampleAndUpsample) {
    GridGeometry g;
    g.size = {5, 4, 3};
    VolumeF v(g, 0.0f);
    for (std::size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = float(i % 7);
    const VolumeF d = downsample_mean(v, 2, 1);
    EXPECT_EQ(d.grid.size[0], 3);
    EXPECT_EQ(d.grid.size[1], 2);
    EXPECT_EQ(d.grid.size[2], 3);
    EXPECT_FLOAT_EQ(d.at(0, 0, 0), (v.at(0, 0, 0) + v.at(1, 0, 0) + v.at(0, 1, 0) + v.at(1, 1, 0)) / 4.0f);
    EXPECT_FLOAT_EQ(d.at(2, 1, 2), (v.at(4, 2, 2) + v.at(4, 3, 2)) / 2.0f);  // partial block
    EXPECT_DOUBLE_EQ(d.grid.origin_mm.x, 0.5);
    // A linear ramp sampled at binned centres comes back exactly in the interior.
    ImageF b(8, 6);
    for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 8; ++x) b.at(x, y) = float(2 * x + 0.5 + 3 * (2 * y + 0.5));
    const ImageF u = upsample_binned(b, 2, 16, 12);
    for (int y = 1; y < 11; ++y)
        for (int x = 1; x < 15; ++x)
            if (!(std::abs(u.at(x, y) - float(x + 3 * y)) < 1e-4f)) ADD_FAILURE() << x << "," << y << " " << u.at(x, y);
}

TEST(SimTumorProjection, MatchesTheReferenceDrrOfTheVoxelisedTumour) {
    Tumor t = make_tumor({10, -5, 4}, 20.0, 30.0, 3);
    const double delta = 0.015;
    GridGeometry g;
    g.size = {72, 72, 72};
    g.spacing_mm = glm::dvec3(0.4);
    g.origin_mm = glm::dvec3(10, -5, 4) - 0.5 * 71 * 0.4;
    VolumeF mu(g, 0.0f);
    std::vector<SolidPtr> s;
    for (const auto& sp : t.spheres) s.push_back(sphere(sp.centre_mm, sp.radius_mm));
    paint(mu, *unite(s), constant_hu(delta));
    const CbctGeometry geom = test_geometry(96, 80, 0.8);
    for (double angle : {0.0, 57.0, 180.0}) {
        const ViewGeometry view = ViewGeometry::make(geom, angle);
        ImageF img(96, 80, 0.0f);
        glm::dvec2 cr;
        ASSERT_TRUE(add_tumor_projection(t, {0, 0, 0}, delta, view, img, cr));
        const ImageF ref = render_drr_cpu(make_mu_volume(mu), view, DrrOptions{});
        double sw = 0, sc = 0, sr = 0, sum_img = 0;
        for (int r = 0; r < 80; ++r)
            for (int c = 0; c < 96; ++c) {
                sw += ref.at(c, r), sc += ref.at(c, r) * c, sr += ref.at(c, r) * r;
                sum_img += img.at(c, r);
            }
        const glm::dvec2 ref_c(sc / sw, sr / sw);
        if (!(glm::length(ref_c - cr) < 0.05)) ADD_FAILURE() << angle << ": " << cr.x << "," << cr.y << " vs " << ref_c.x << "," << ref_c.y;
        if (!(std::abs(sum_img - sw) < 0.01 * sw)) ADD_FAILURE() << "integral " << sum_img << " vs " << sw;
        // And the projected 3D centroid (perspective makes it differ only at second order).
        glm::dvec2 pc;
        ASSERT_TRUE(view.project(t.centroid_mm, pc));
        if (!(glm::length(pc - cr) < 0.05)) ADD_FAILURE() << "projected centroid " << pc.x << "," << pc.y;
    }
}

TEST(SimDetector, PoissonNoiseVarianceMatchesThePhotonCount) {
    for (auto [p, i0] : {std::pair{2.0, 1.0e4}, std::pair{0.5, 3.0e3}, std::pair{4.0, 2.0e3}}) {
        DetectorParams dp;
        dp.photons_per_pixel = i0;
        dp.spr = 0.0;
        dp.blur_px = 0.8;  // blur acts on the expectation: a flat field stays flat
        dp.gain_error = 0.0;
        dp.beam_hardening = 0.0;
        dp.electronic_noise = 0.0;
        const DetectorModel det(dp, 200, 200, 0.8, 1);
        Rng rng(42);
        const ImageF out = det.measure(ImageF(200, 200, float(p)), rng);
        double s = 0, s2 = 0;
        for (float v : out.px) s += v, s2 += double(v) * v;
        const double n = double(out.px.size()), mean = s / n, var = s2 / n - mean * mean;
        const double lambda = i0 * std::exp(-p), expect = 1.0 / lambda;
        // Delta method to second order: var ≈ 1/λ + 1.5/λ²; 40000 samples: ±1.5% sampling error.
        if (!(std::abs(var / (expect + 1.5 * expect * expect) - 1.0) < 0.05))
            ADD_FAILURE() << "p " << p << " I0 " << i0 << ": variance " << var << " vs " << expect;
        if (!(std::abs(mean - (p + 0.5 / lambda)) < 4.0 * std::sqrt(var / n) + 1e-4))
            ADD_FAILURE() << "mean " << mean << " vs " << p;
    }
}

TEST(SimDetector, ScatterBlurAndGainOnAFlatField) {
    DetectorParams dp;
    dp.noise = false;
    dp.spr = 0.3;
    dp.gain_error = 0.0;
    dp.beam_hardening = 0.0;
    const DetectorModel det(dp, 96, 64, 0.8, 1);
    Rng rng(1);
    const ImageF out = det.measure(ImageF(96, 64, 1.5f), rng);
    // Scatter adds spr × primary on a flat field: −ln(e^−p (1 + spr)).
    for (float v : out.px)
        if (!(std::abs(v - (1.5 - std::log(1.3))) < 1e-5)) {
            ADD_FAILURE() << v;
            break;
        }
    dp.spr = 0.0;
    dp.gain_error = 0.01;
    const DetectorModel g(dp, 256, 256, 0.8, 9);
    double s = 0, s2 = 0, mx = 0;
    for (float v : g.gain().px) s += v - 1.0, s2 += (v - 1.0) * (v - 1.0), mx = std::max(mx, std::abs(v - 1.0));
    const double n = 256.0 * 256.0, sd = std::sqrt(s2 / n - (s / n) * (s / n));
    EXPECT_LE(mx, 0.0116);
    EXPECT_GT(sd, 0.001);
    // Blur conserves the sum and widens an edge.
    ImageF e(40, 10, 0.0f);
    for (int y = 0; y < 10; ++y)
        for (int x = 20; x < 40; ++x) e.at(x, y) = 1.0f;
    const ImageF b = gaussian_blur(e, 1.0);
    EXPECT_NEAR(b.at(19, 5) + b.at(20, 5), 1.0, 1e-5);  // symmetric about the edge
    EXPECT_GT(b.at(19, 5), 0.1f);
}

TEST(SimDetector, BeamHardeningAndElectronicNoise) {
    DetectorParams dp;
    dp.noise = false;
    dp.spr = 0.0;
    dp.gain_error = 0.0;
    dp.blur_px = 0.0;
    dp.beam_hardening = 0.02;
    Rng rng(1);
    const ImageF out = DetectorModel(dp, 8, 8, 0.8, 1).measure(ImageF(8, 8, 5.0f), rng);
    EXPECT_NEAR(out.px[0], 5.0 - 0.02 * 25.0, 1e-5);
    // Read-out noise adds variance sigma² in counts: var(p) ≈ (λ + σ²) / λ².
    dp.noise = true;
    dp.beam_hardening = 0.0;
    dp.electronic_noise = 20.0;
    dp.photons_per_pixel = 400.0;
    const ImageF n = DetectorModel(dp, 200, 200, 0.8, 1).measure(ImageF(200, 200, 0.0f), rng);
    double s = 0, s2 = 0;
    for (float v : n.px) s += v, s2 += double(v) * v;
    const double mean = s / n.px.size(), var = s2 / n.px.size() - mean * mean;
    const double expect = (400.0 + 400.0) / (400.0 * 400.0);
    if (!(std::abs(var / expect - 1.0) < 0.05)) ADD_FAILURE() << var << " vs " << expect;
}

TEST(SimEnergy, BoneContrastDiffersFromTheCt) {
    EnergyModel e;
    EXPECT_EQ(e.mu(-1000.0), 0.0f);
    EXPECT_NEAR(e.mu(0.0), 0.0193 * 0.98, 1e-7);
    EXPECT_NEAR(e.mu(1000.0), 0.0193 * 0.98 * (1.1 + 1.35 * 0.9), 1e-7);
    EXPECT_NEAR(e.mu(100.0 + 1e-6), e.mu(100.0 - 1e-6), 1e-7);  // continuous
    // The CT's own scale would give 2 × mu_water at 1000 HU; ours is steeper.
    EXPECT_GT(e.mu(1000.0) / e.mu(0.0), 2.1);
}
