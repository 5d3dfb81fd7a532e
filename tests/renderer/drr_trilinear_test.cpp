// Trilinear ray march: exact on uniform volumes (clip, outer half voxel, partial last step),
// converging to an independent double-precision integral of the trilinear interpolant.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/errors.h"
#include "renderer/drr_cpu.h"
#include "tests/renderer/drr_test_util.h"

namespace lt {
namespace {

using test::centred_grid;
using test::chord_in_box;
using test::small_cbct;

// The test's own trilinear interpolant (clamp to edge inside the box, 0 outside).
double interp(const VolumeF& v, glm::dvec3 x) {
    const auto& n = v.grid.size;
    int i0[3], i1[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        if (x[a] < -0.5 || x[a] > n[a] - 0.5) return 0.0;
        const double c = std::min(std::max(x[a], 0.0), double(n[a] - 1));
        i0[a] = std::min(int(std::floor(c)), std::max(0, n[a] - 2));
        i1[a] = std::min(i0[a] + 1, n[a] - 1);
        f[a] = c - i0[a];
    }
    double s = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        double w = 1.0;
        int idx[3];
        for (int a = 0; a < 3; ++a) {
            const bool hi = corner >> a & 1;
            w *= hi ? f[a] : 1.0 - f[a];
            idx[a] = hi ? i1[a] : i0[a];
        }
        s += w * v.at(idx[0], idx[1], idx[2]);
    }
    return s;
}

// ∫ interp along a->b (world): split where any index coordinate crosses an integer or a box
// face; the interpolant is a cubic on each piece, so 3-point Gauss-Legendre is exact.
double reference_integral(const VolumeF& v, const glm::dvec3& a_w, const glm::dvec3& b_w) {
    const glm::dvec3 a = v.grid.world_to_index(a_w), d = v.grid.world_to_index(b_w) - a;
    std::vector<double> ts{0.0, 1.0};
    for (int ax = 0; ax < 3; ++ax) {
        if (d[ax] == 0.0) continue;
        for (double plane = -0.5; plane <= v.grid.size[ax] - 0.5; plane += 0.5) {
            if (plane != -0.5 && plane != v.grid.size[ax] - 0.5 && plane != std::floor(plane)) continue;
            const double t = (plane - a[ax]) / d[ax];
            if (t > 0.0 && t < 1.0) ts.push_back(t);
        }
    }
    std::sort(ts.begin(), ts.end());
    const double gx[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, gw[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    double sum = 0.0;
    for (std::size_t p = 0; p + 1 < ts.size(); ++p) {
        const double t0 = ts[p], t1 = ts[p + 1], h = 0.5 * (t1 - t0), m = 0.5 * (t0 + t1);
        for (int q = 0; q < 3; ++q) sum += gw[q] * h * interp(v, a + (m + h * gx[q]) * d);
    }
    return sum * glm::length(b_w - a_w);
}

TEST(DrrTrilinear, UniformVolumeIsExactForAnyStep) {
    // A uniform volume interpolates to the constant everywhere in its box (outer half voxel
    // included), so the midpoint rule with a partial last step gives mu × chord exactly.
    const GridGeometry grid = centred_grid({20, 14, 9}, {1.0, 1.3, 2.0}, {1.0, 0.0, -2.0});
    const MuVolume vol = make_mu_volume(VolumeF(grid, 0.02f));
    const glm::dvec3 lo = grid.index_to_world(glm::dvec3(-0.5)), hi = grid.index_to_world(glm::dvec3(19.5, 13.5, 8.5));
    const ViewGeometry view = ViewGeometry::make(small_cbct(30, 24, 1.6), 27.0);
    for (double step : {1.0, 0.37, 3.0}) {
        SCOPED_TRACE(step);
        DrrOptions o;
        o.method = DrrMethod::Trilinear;
        o.step_vox = step;
        const ImageF img = render_drr_cpu(vol, view, o);
        int hits = 0;
        for (int r = 0; r < view.rows; ++r)
            for (int c = 0; c < view.cols; ++c) {
                const double want = 0.02 * chord_in_box(view.source_mm, view.pixel_to_world(c, r), lo, hi);
                if (want > 0) ++hits;
                if (!(std::abs(img.at(c, r) - want) <= 1e-5 * want + 1e-7))
                    ADD_FAILURE() << "pixel " << c << "," << r << ": " << img.at(c, r) << " vs " << want;
            }
        EXPECT_GT(hits, 300);
    }
}

TEST(DrrTrilinear, SingleSliceUniform) {
    const GridGeometry grid = centred_grid({16, 16, 1}, {1.0, 1.0, 3.0});
    const MuVolume vol = make_mu_volume(VolumeF(grid, 0.01f));
    // Nearly horizontal ray through the 3 mm slab: enters and leaves through the x faces.
    const glm::dvec3 a(-100, 0.3, -0.2), b(100, -0.4, 0.7);
    const double want = 0.01 * chord_in_box(a, b, glm::dvec3(-8, -8, -1.5), glm::dvec3(8, 8, 1.5));
    EXPECT_GT(want, 0.1);
    EXPECT_NEAR(integrate_ray_trilinear(vol, a, b, 0.7), want, 1e-7);
    EXPECT_NEAR(integrate_ray_exact(vol, a, b), want, 1e-7);
}

TEST(DrrTrilinear, ErrorShrinksWithStep) {
    // A smooth blob plus a ramp: the interpolant is a different cubic in every cell.
    const GridGeometry grid = centred_grid({28, 24, 20}, {1.0, 1.2, 1.5});
    VolumeF v(grid, 0.0f);
    for (int k = 0; k < 20; ++k)
        for (int j = 0; j < 24; ++j)
            for (int i = 0; i < 28; ++i) {
                const glm::dvec3 p = grid.index_to_world(glm::dvec3(i, j, k));
                v.at(i, j, k) = float(0.02 * std::exp(-glm::dot(p, p) / (2 * 36.0)) + 0.0004 * (p.x + 20.0));
            }
    const MuVolume vol = make_mu_volume(v);
    const ViewGeometry view = ViewGeometry::make(small_cbct(12, 10, 3.0), 33.0);
    // RMS relative error over the rays: the midpoint rule's error is O(step^2) overall, but
    // single rays can meet the cell kinks luckily at one step, so look at the RMS.
    std::vector<double> rms_err;
    for (double step : {2.0, 1.0, 0.5, 0.25, 0.125}) {
        double sum2 = 0.0;
        int n = 0;
        for (int r = 0; r < view.rows; ++r)
            for (int c = 0; c < view.cols; ++c) {
                const glm::dvec3 e = view.pixel_to_world(c, r);
                const double want = reference_integral(v, view.source_mm, e);
                ASSERT_GT(want, 0.01);
                const double rel = (integrate_ray_trilinear(vol, view.source_mm, e, step) - want) / want;
                sum2 += rel * rel;
                ++n;
            }
        rms_err.push_back(std::sqrt(sum2 / n));
    }
    for (std::size_t s = 1; s < rms_err.size(); ++s)
        if (!(rms_err[s] < 0.8 * rms_err[s - 1]))
            ADD_FAILURE() << "step index " << s << ": RMS relative error " << rms_err[s] << " after " << rms_err[s - 1];
    // Four halvings of an O(step^2) error: at least a factor 20 overall, and small in absolute terms.
    if (!(rms_err.back() < rms_err.front() / 20.0)) ADD_FAILURE() << "from " << rms_err.front() << " to " << rms_err.back();
    if (!(rms_err.back() < 1e-5)) ADD_FAILURE() << "finest step RMS error " << rms_err.back();
    std::printf("trilinear RMS relative error, steps 2..0.125 voxel: %.2e %.2e %.2e %.2e %.2e\n", rms_err[0], rms_err[1],
                rms_err[2], rms_err[3], rms_err[4]);
}

TEST(DrrTrilinear, MissesAndBadSteps) {
    const GridGeometry grid = centred_grid({10, 10, 10}, glm::dvec3(1.0));
    const MuVolume vol = make_mu_volume(VolumeF(grid, 0.01f));
    EXPECT_EQ(integrate_ray_trilinear(vol, {-100, 7, 0}, {100, 7, 0}, 1.0), 0.0);
    EXPECT_EQ(integrate_ray_trilinear(vol, {5, -100, 0}, {5, 100, 0}, 1.0), 0.0);  // upper face
    EXPECT_THROW(integrate_ray_trilinear(vol, {-100, 0, 0}, {100, 0, 0}, 0.0), UsageError);
    EXPECT_THROW(integrate_ray_trilinear(vol, {-100, 0, 0}, {100, 0, 0}, std::nan("")), UsageError);
    DrrOptions o;
    o.method = DrrMethod::Trilinear;
    o.step_vox = -1.0;
    EXPECT_THROW(render_drr_cpu(vol, ViewGeometry::make(small_cbct(4, 4, 1.0), 0.0), o), UsageError);
}

TEST(DrrTrilinear, ValuesJustOutsideTheNonZeroBoxStillCount) {
    // One non-zero voxel in the middle: the interpolant spreads over its neighbours' cells,
    // beyond the non-zero box; the clip must keep that part. A ray along x through the voxel
    // centre sees a hat function of height mu and base 2 voxels: integral mu × 1 voxel.
    VolumeF v(centred_grid({9, 9, 9}, glm::dvec3(2.0)), 0.0f);
    v.at(4, 4, 4) = 0.05f;
    const MuVolume vol = make_mu_volume(v);
    EXPECT_NEAR(integrate_ray_trilinear(vol, {-50, 0, 0}, {50, 0, 0}, 0.01), double(0.05f) * 2.0, 1e-6);
    EXPECT_NEAR(integrate_ray_exact(vol, {-50, 0, 0}, {50, 0, 0}), double(0.05f) * 2.0, 1e-9);
}

}  // namespace
}  // namespace lt
