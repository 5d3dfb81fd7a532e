// Exact (Siddon/Jacobs) DRR against closed-form chord lengths.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "core/errors.h"
#include "renderer/attenuation.h"
#include "renderer/drr_cpu.h"
#include "tests/renderer/drr_test_util.h"

namespace lt {
namespace {

using test::centred_grid;
using test::chord_in_box;
using test::chord_in_ellipsoid;
using test::small_cbct;

// A voxel-aligned box of constant mu: the exact DRR must equal mu × chord to float precision.
struct AlignedBox {
    GridGeometry grid;
    std::array<int, 3> lo, hi;  // inclusive voxel range
    float mu;
    VolumeF volume() const {
        VolumeF v(grid, 0.0f);
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) v.at(i, j, k) = mu;
        return v;
    }
    glm::dvec3 world_lo() const { return grid.index_to_world(glm::dvec3(lo[0], lo[1], lo[2]) - 0.5); }
    glm::dvec3 world_hi() const { return grid.index_to_world(glm::dvec3(hi[0], hi[1], hi[2]) + 0.5); }
};

// Compares every pixel with mu × chord; returns the number of pixels whose ray hits the box.
int expect_matches_box(const ImageF& img, const ViewGeometry& view, const AlignedBox& box, double rel_tol) {
    int hits = 0;
    for (int r = 0; r < view.rows; ++r)
        for (int c = 0; c < view.cols; ++c) {
            const double want =
                box.mu * chord_in_box(view.source_mm, view.pixel_to_world(c, r), box.world_lo(), box.world_hi());
            const double got = img.at(c, r);
            if (want > 0) ++hits;
            const double err = std::abs(got - want);
            if (!(err <= rel_tol * want + 1e-7))
                ADD_FAILURE() << "pixel " << c << "," << r << ": " << got << " vs " << want;
        }
    return hits;
}

TEST(DrrExact, AlignedBoxAtManyAnglesIsExact) {
    // Off-centre box in an anisotropic, off-origin grid; angles include the cardinal and
    // 45-degree ones where rays run along voxel diagonals and planes.
    AlignedBox box{centred_grid({40, 30, 20}, {1.0, 1.2, 1.5}, {3.0, -2.0, 1.0}), {5, 4, 3}, {30, 25, 15}, 0.02f};
    const MuVolume vol = make_mu_volume(box.volume());
    const CbctGeometry g = small_cbct(48, 40, 2.0, glm::dvec3(1.0, 0.5, -0.5));
    for (double angle : {0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 12.3, 301.7}) {
        SCOPED_TRACE(angle);
        const ViewGeometry view = ViewGeometry::make(g, angle);
        const ImageF img = render_drr_cpu(vol, view);
        ASSERT_EQ(img.width, 48);
        ASSERT_EQ(img.height, 40);
        const int hits = expect_matches_box(img, view, box, 1e-5);
        EXPECT_GT(hits, 200);
    }
}

TEST(DrrExact, AnisotropicThickSlicesAlignedBox) {
    // 0.5 x 0.5 x 5 mm voxels, as in a thick-slice CT.
    AlignedBox box{centred_grid({80, 60, 8}, {0.5, 0.5, 5.0}), {10, 12, 1}, {70, 40, 6}, 0.03f};
    const MuVolume vol = make_mu_volume(box.volume());
    const CbctGeometry g = small_cbct(40, 40, 2.0);
    for (double angle : {0.0, 45.0, 90.0, 160.0}) {
        SCOPED_TRACE(angle);
        const ViewGeometry view = ViewGeometry::make(g, angle);
        EXPECT_GT(expect_matches_box(render_drr_cpu(vol, view), view, box, 1e-5), 200);
    }
}

TEST(DrrExact, SingleSliceVolume) {
    AlignedBox box{centred_grid({30, 24, 1}, {1.0, 1.0, 3.0}), {2, 3, 0}, {25, 20, 0}, 0.05f};
    const MuVolume vol = make_mu_volume(box.volume());
    const CbctGeometry g = small_cbct(32, 32, 0.4);  // rows span about +-6 mm at the isocentre
    for (double angle : {0.0, 90.0, 33.0}) {
        SCOPED_TRACE(angle);
        const ViewGeometry view = ViewGeometry::make(g, angle);
        // Some rows see the 3 mm slab, the others must be exactly 0.
        EXPECT_GT(expect_matches_box(render_drr_cpu(vol, view), view, box, 1e-5), 100);
    }
}

// Ray-sphere / ray-ellipsoid chords, the shape voxelised with fractional occupancy.
// Oracles and why:
// - Envelope (rigorous): a voxel is full wherever the shape contains the ball of the voxel's
//   diagonal around a point, empty where that ball misses it, so every ray's DRR lies
//   between mu × the chords through the shape shrunk and grown by one voxel diagonal
//   (for an ellipsoid: scaled by 1 -+ diagonal / smallest radius, which is inside/outside
//   those). Catches gross errors anywhere, including near the silhouette.
// - Projected mass and centroid: fractional occupancy preserves the mass, so the sum and
//   the centroid of the DRR over a detector that sees the whole shadow must match the
//   analytic image up to the pixel sampling's aliasing (0.5 % and 0.05 px; measured up to
//   0.25 % and 0.035 px).
// - Interior rays: a ray through a voxel column sees the chord averaged over the column's
//   footprint, off by up to half a voxel times the chord's slope (at most 2 for rays within
//   0.7 of the radius), so the mean absolute error there must stay under 0.5 voxel of chord
//   (measured 0.15 to 0.36).
void check_ellipsoid(const GridGeometry& grid, glm::dvec3 centre, glm::dvec3 radii, double angle_deg,
                     double* out_mean_err_mm = nullptr) {
    const float mu = 0.02f;
    const double rmin = std::min(radii.x, std::min(radii.y, radii.z));
    const VolumeF v = test::voxelise(grid, mu, [&](const glm::dvec3& p) {
        return (glm::length((p - centre) / radii) - 1.0) * rmin;  // a lower bound on the distance
    });
    const MuVolume vol = make_mu_volume(v);
    const CbctGeometry g = small_cbct(80, 64, 1.2, centre * 0.5);
    const ViewGeometry view = ViewGeometry::make(g, angle_deg);
    const ImageF img = render_drr_cpu(vol, view);
    const double h = std::min(grid.spacing_mm.x, std::min(grid.spacing_mm.y, grid.spacing_mm.z));
    const double diag = glm::length(grid.spacing_mm);
    const glm::dvec3 shrunk = radii * (1.0 - diag / rmin), grown = radii * (1.0 + diag / rmin);
    double sum_got = 0.0, sum_want = 0.0, sum_err = 0.0;
    glm::dvec2 c_got(0.0), c_want(0.0);
    int n_inner = 0, n_hit = 0;
    for (int r = 0; r < view.rows; ++r)
        for (int c = 0; c < view.cols; ++c) {
            const glm::dvec3 a = view.source_mm, b = view.pixel_to_world(c, r);
            const double got = img.at(c, r), want = mu * chord_in_ellipsoid(a, b, centre, radii);
            const double lo = mu * chord_in_ellipsoid(a, b, centre, shrunk), hi = mu * chord_in_ellipsoid(a, b, centre, grown);
            if (!(got >= lo - 1e-6 && got <= hi + 1e-6))
                ADD_FAILURE() << "pixel " << c << "," << r << ": " << got << " outside [" << lo << ", " << hi << "]";
            if (c == 0 || r == 0 || c == view.cols - 1 || r == view.rows - 1) {
                EXPECT_EQ(hi, 0.0) << "test set-up: the detector must see the whole shadow";
            }
            sum_got += got;
            sum_want += want;
            c_got += got * glm::dvec2(c, r);
            c_want += want * glm::dvec2(c, r);
            if (want > 0) ++n_hit;
            if (chord_in_ellipsoid(a, b, centre, 0.7 * radii) > 0.0) {
                sum_err += std::abs(got - want);
                ++n_inner;
            }
        }
    ASSERT_GT(n_inner, 200);
    ASSERT_GT(n_hit, 500);
    const double mass_err = std::abs(sum_got - sum_want) / sum_want;
    const glm::dvec2 centroid_err = c_got / sum_got - c_want / sum_want;
    const double mean_err_vox = sum_err / n_inner / (mu * h);
    if (!(mass_err < 5e-3)) ADD_FAILURE() << "projected mass off by " << mass_err;
    if (!(std::abs(centroid_err.x) < 0.05 && std::abs(centroid_err.y) < 0.05))
        ADD_FAILURE() << "centroid off by " << centroid_err.x << ", " << centroid_err.y << " px";
    if (!(mean_err_vox < 0.5)) ADD_FAILURE() << "interior mean error " << mean_err_vox << " voxel";
    std::printf("ellipsoid %.0f deg: mass %.1e, centroid %.1e %.1e px, interior mean error %.3f voxel\n", angle_deg,
                mass_err, centroid_err.x, centroid_err.y, mean_err_vox);
    if (out_mean_err_mm) *out_mean_err_mm = mean_err_vox * h;
}

TEST(DrrExact, SphereMatchesChords) {
    const GridGeometry grid = centred_grid({56, 56, 56}, {1.0, 1.0, 1.0}, {2.0, -1.0, 0.5});
    for (double angle : {0.0, 45.0, 72.0}) {
        SCOPED_TRACE(angle);
        check_ellipsoid(grid, {2.3, -1.7, 0.9}, {20.0, 20.0, 20.0}, angle);
    }
}

TEST(DrrExact, EllipsoidMatchesChords) {
    const GridGeometry grid = centred_grid({64, 44, 32}, {1.0, 1.0, 1.25});
    for (double angle : {0.0, 90.0, 135.0}) {
        SCOPED_TRACE(angle);
        check_ellipsoid(grid, {0.7, 0.3, -0.4}, {26.0, 16.0, 14.0}, angle);
    }
}

TEST(DrrExact, SphereErrorShrinksWithVoxelSize) {
    // Same sphere, voxels of 2 mm and 1 mm: the voxelisation error (mm of chord) must drop.
    const glm::dvec3 c(1.1, -0.6, 0.3);
    double err_coarse = 0.0, err_fine = 0.0;
    check_ellipsoid(centred_grid({28, 28, 28}, glm::dvec3(2.0)), c, glm::dvec3(20.0), 30.0, &err_coarse);
    check_ellipsoid(centred_grid({56, 56, 56}, glm::dvec3(1.0)), c, glm::dvec3(20.0), 30.0, &err_fine);
    if (!(err_fine < 0.75 * err_coarse)) ADD_FAILURE() << "coarse " << err_coarse << " mm, fine " << err_fine << " mm";
}

TEST(DrrExact, ThinCylinderWithThickSlices) {
    // A cylinder along z on 0.5 x 0.5 x 5 mm voxels: the fill of a voxel depends only on its
    // in-plane square, so the chord is the ray-cylinder one for any ray elevation, within the
    // envelope of the cylinders shrunk and grown by the in-plane voxel diagonal (see above),
    // and on interior rays within half a voxel times the chord's slope.
    const GridGeometry grid = centred_grid({100, 100, 10}, {0.5, 0.5, 5.0});
    const double R = 18.0, diag = 0.5 * std::sqrt(2.0);
    const float mu = 0.02f;
    const VolumeF v = test::voxelise(grid, mu, [&](const glm::dvec3& p) { return std::hypot(p.x, p.y) - R; });
    const MuVolume vol = make_mu_volume(v);
    const CbctGeometry g = small_cbct(40, 30, 1.6);
    const double zlo = grid.index_to_world(glm::dvec3(0, 0, -0.5)).z, zhi = grid.index_to_world(glm::dvec3(0, 0, 9.5)).z;
    for (double angle : {0.0, 45.0, 90.0}) {
        SCOPED_TRACE(angle);
        const ViewGeometry view = ViewGeometry::make(g, angle);
        const ImageF img = render_drr_cpu(vol, view);
        auto chord = [&](const glm::dvec3& a, const glm::dvec3& b, double radius) {
            // Infinite cylinder (an ellipsoid with a huge z radius), clipped to the slab in z.
            const glm::dvec3 d = b - a;
            const double t0 = (zlo - a.z) / d.z, t1 = (zhi - a.z) / d.z;
            return chord_in_ellipsoid(a + std::min(t0, t1) * d, a + std::max(t0, t1) * d, glm::dvec3(0.0),
                                      glm::dvec3(radius, radius, 1e9));
        };
        int n_inner = 0;
        double sum_err = 0.0;
        for (int r = 0; r < view.rows; ++r)
            for (int c = 0; c < view.cols; ++c) {
                const glm::dvec3 a = view.source_mm, b = view.pixel_to_world(c, r);
                const double got = img.at(c, r);
                const double lo = mu * chord(a, b, R - diag), hi = mu * chord(a, b, R + diag);
                if (!(got >= lo - 1e-6 && got <= hi + 1e-6))
                    ADD_FAILURE() << "pixel " << c << "," << r << ": " << got << " outside [" << lo << ", " << hi << "]";
                if (chord(a, b, 0.7 * R) > 0.0) {
                    sum_err += std::abs(got - mu * chord(a, b, R));
                    ++n_inner;
                }
            }
        ASSERT_GT(n_inner, 300);
        const double mean_err_vox = sum_err / n_inner / (mu * 0.5);
        if (!(mean_err_vox < 0.5)) ADD_FAILURE() << "interior mean error " << mean_err_vox << " in-plane voxel";
    }
}

TEST(DrrExact, RaysThatMissOrGrazeGiveZero) {
    const GridGeometry grid = centred_grid({10, 10, 10}, {1.0, 1.0, 1.0});  // box [-5, 5]^3 mm
    const MuVolume vol = make_mu_volume(VolumeF(grid, 0.01f));
    // Misses entirely.
    EXPECT_EQ(integrate_ray_exact(vol, {-100, 7, 0}, {100, 7, 0}), 0.0);
    EXPECT_EQ(integrate_ray_exact(vol, {-100, -100, 0}, {100, -80, 0}), 0.0);
    // Runs along the upper x face (x = +5): half-open voxels, so outside.
    EXPECT_EQ(integrate_ray_exact(vol, {5, -100, 0.3}, {5, 100, 0.3}), 0.0);
    // Touches the box only at its edge x = 5, y = 5 (diagonal through that edge line).
    EXPECT_EQ(integrate_ray_exact(vol, {0, 10, 0.2}, {10, 0, 0.2}), 0.0);
    // Along that edge itself.
    EXPECT_EQ(integrate_ray_exact(vol, {5, 5, -100}, {5, 5, 100}), 0.0);
    // Only through a corner.
    EXPECT_EQ(integrate_ray_exact(vol, {15, 5, 5}, {5, 5, 15}), 0.0);
    // Segment that stops before the volume.
    EXPECT_EQ(integrate_ray_exact(vol, {-100, 0, 0}, {-6, 0, 0}), 0.0);
    // Along the lower x face (x = -5): inside (half-open), the full 10 mm.
    EXPECT_NEAR(integrate_ray_exact(vol, {-5, -100, 0.3}, {-5, 100, 0.3}), double(0.01f) * 10.0, 1e-9);
    // Segment ending inside: only the part inside counts (from y = -5 to y = 1.25).
    EXPECT_NEAR(integrate_ray_exact(vol, {0.2, -100, 0.3}, {0.2, 1.25, 0.3}), double(0.01f) * 6.25, 1e-9);
}

TEST(DrrExact, RaysAlongVoxelPlanesTakeTheUpperVoxel) {
    // Values depend on i and k; rays along y exactly on the planes between voxels.
    const GridGeometry grid = centred_grid({4, 6, 4}, {1.0, 2.0, 1.0});  // x, z voxel faces at -2,-1,0,1,2
    VolumeF v(grid, 0.0f);
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 6; ++j)
            for (int i = 0; i < 4; ++i) v.at(i, j, k) = 0.001f * float(1 + i + 10 * k);
    const MuVolume vol = make_mu_volume(v);
    const double len = 12.0;  // 6 voxels of 2 mm along y
    auto ray_y = [&](double x, double z) { return integrate_ray_exact(vol, {x, -50, z}, {x, 50, z}); };
    auto ray_minus_y = [&](double x, double z) { return integrate_ray_exact(vol, {x, 50, z}, {x, -50, z}); };
    // Through voxel centres (i = 1, k = 2 at x = -0.5, z = 0.5).
    EXPECT_NEAR(ray_y(-0.5, 0.5), double(v.at(1, 0, 2)) * len, 1e-9);
    // On the plane x = 0 between i = 1 and i = 2: takes i = 2; same in either direction.
    EXPECT_NEAR(ray_y(0.0, 0.5), double(v.at(2, 0, 2)) * len, 1e-9);
    EXPECT_NEAR(ray_minus_y(0.0, 0.5), double(v.at(2, 0, 2)) * len, 1e-9);
    // On the edge x = 0, z = 0: i = 2, k = 2.
    EXPECT_NEAR(ray_y(0.0, 0.0), double(v.at(2, 0, 2)) * len, 1e-9);
    // On the lower faces x = -2, z = -2: i = 0, k = 0.
    EXPECT_NEAR(ray_y(-2.0, -2.0), double(v.at(0, 0, 0)) * len, 1e-9);
    // Segments that start inside the volume exactly on the plane x = 0: each direction
    // takes the voxels it moves into (i = 2, 3 going +x; i = 1, 0 going -x).
    EXPECT_NEAR(integrate_ray_exact(vol, {0, 0.3, 0.5}, {2, 0.3, 0.5}), double(v.at(2, 0, 2)) + double(v.at(3, 0, 2)), 1e-9);
    EXPECT_NEAR(integrate_ray_exact(vol, {0, 0.3, 0.5}, {-2, 0.3, 0.5}), double(v.at(1, 0, 2)) + double(v.at(0, 0, 2)), 1e-9);
    EXPECT_NEAR(integrate_ray_exact(vol, {0, 0.3, 0.5}, {1, 0.3, 0.5}), double(v.at(2, 0, 2)), 1e-9);
    // ... and segments that end exactly on it.
    EXPECT_NEAR(integrate_ray_exact(vol, {-1, 0.3, 0.5}, {0, 0.3, 0.5}), double(v.at(1, 0, 2)), 1e-9);
    EXPECT_NEAR(integrate_ray_exact(vol, {1, 0.3, 0.5}, {0, 0.3, 0.5}), double(v.at(2, 0, 2)), 1e-9);
    // A ray in the plane z = 0 at 45 degrees in x-y crosses voxel corners exactly.
    const double diag = integrate_ray_exact(vol, {-2, -2, 0}, {2, 2, 0});
    double want = 0.0;  // x from -2 to 2 through i = 0..3 at k = 2, each piece sqrt(1 + 1) mm long
    for (int i = 0; i < 4; ++i) want += double(v.at(i, 0, 2)) * std::sqrt(2.0);
    EXPECT_NEAR(diag, want, 1e-9);
}

// The same voxels placed with a non-identity direction matrix (axes permuted and flipped)
// must give the same DRR as with the identity.
TEST(DrrExact, DirectionMatrixMatchesEquivalentIdentityVolume) {
    const GridGeometry g1 = centred_grid({20, 16, 12}, {1.0, 1.5, 2.0}, {1.0, 2.0, -1.0});
    VolumeF v1(g1, 0.0f);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 0.03f);
    for (float& x : v1.voxels) x = u(rng);
    // New grid: i' runs along world -y, j' along world +z, k' along world -x.
    GridGeometry g2;
    g2.size = {16, 12, 20};
    g2.spacing_mm = {1.5, 2.0, 1.0};
    g2.direction = glm::dmat3(glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1), glm::dvec3(-1, 0, 0));  // columns
    // Voxel (i', j', k') is voxel (i, j, k) = (19 - k', 15 - i', j') of v1.
    g2.origin_mm = g1.index_to_world(glm::dvec3(19, 15, 0));
    VolumeF v2(g2, 0.0f);
    for (int k = 0; k < 20; ++k)
        for (int j = 0; j < 12; ++j)
            for (int i = 0; i < 16; ++i) {
                v2.at(i, j, k) = v1.at(19 - k, 15 - i, j);
                // Both grids put this voxel at the same world point.
                const glm::dvec3 d = g2.index_to_world(glm::dvec3(i, j, k)) - g1.index_to_world(glm::dvec3(19 - k, 15 - i, j));
                ASSERT_LT(glm::length(d), 1e-9);
            }
    const MuVolume m1 = make_mu_volume(v1), m2 = make_mu_volume(v2);
    const CbctGeometry g = small_cbct(36, 30, 1.6);
    for (double angle : {0.0, 45.0, 90.0, 200.0}) {
        SCOPED_TRACE(angle);
        const ViewGeometry view = ViewGeometry::make(g, angle);
        const ImageF a = render_drr_cpu(m1, view), b = render_drr_cpu(m2, view);
        int nonzero = 0;
        for (std::size_t p = 0; p < a.px.size(); ++p) {
            if (a.px[p] > 0) ++nonzero;
            if (!(std::abs(a.px[p] - b.px[p]) <= 1e-5 * a.px[p] + 1e-7))
                ADD_FAILURE() << "pixel " << p << ": " << a.px[p] << " vs " << b.px[p];
        }
        EXPECT_GT(nonzero, 300);
    }
}

// A box aligned with an obliquely rotated grid: the chord is the ray's in the box's own frame.
TEST(DrrExact, ObliqueDirectionMatrixBox) {
    const double a = 30.0 * M_PI / 180.0, b = 12.0 * M_PI / 180.0;
    const glm::dmat3 rz(glm::dvec3(std::cos(a), std::sin(a), 0), glm::dvec3(-std::sin(a), std::cos(a), 0), glm::dvec3(0, 0, 1));
    const glm::dmat3 rx(glm::dvec3(1, 0, 0), glm::dvec3(0, std::cos(b), std::sin(b)), glm::dvec3(0, -std::sin(b), std::cos(b)));
    GridGeometry grid;
    grid.size = {30, 24, 16};
    grid.spacing_mm = {1.0, 1.25, 1.5};
    grid.direction = rx * rz;
    grid.origin_mm = glm::dvec3(-12.0, -9.0, -10.0);
    AlignedBox box{grid, {4, 3, 2}, {25, 20, 12}, 0.025f};
    const MuVolume vol = make_mu_volume(box.volume());
    const CbctGeometry g = small_cbct(40, 40, 2.0);
    for (double angle : {0.0, 45.0, 90.0, 135.0, 180.0}) {
        SCOPED_TRACE(angle);
        const ViewGeometry view = ViewGeometry::make(g, angle);
        const ImageF img = render_drr_cpu(vol, view);
        int hits = 0;
        for (int r = 0; r < view.rows; ++r)
            for (int c = 0; c < view.cols; ++c) {
                // Into the grid's index frame (scaled back to mm so the chord is in mm).
                const glm::dvec3 s = grid.world_to_index(view.source_mm) * grid.spacing_mm;
                const glm::dvec3 e = grid.world_to_index(view.pixel_to_world(c, r)) * grid.spacing_mm;
                const glm::dvec3 lo = (glm::dvec3(4, 3, 2) - 0.5) * grid.spacing_mm, hi = (glm::dvec3(25, 20, 12) + 0.5) * grid.spacing_mm;
                const double want = box.mu * chord_in_box(s, e, lo, hi);
                if (want > 0) ++hits;
                if (!(std::abs(img.at(c, r) - want) <= 1e-5 * want + 1e-7))
                    ADD_FAILURE() << "pixel " << c << "," << r << ": " << img.at(c, r) << " vs " << want;
            }
        EXPECT_GT(hits, 150);
    }
}

TEST(DrrExact, RoiEqualsTheSamePixelsOfTheFullRender) {
    const GridGeometry grid = centred_grid({24, 20, 16}, {1.0, 1.0, 1.5});
    VolumeF v(grid, 0.0f);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 0.03f);
    for (float& x : v.voxels) x = u(rng);
    const MuVolume vol = make_mu_volume(v);
    const ViewGeometry view = ViewGeometry::make(small_cbct(50, 44, 1.0), 37.0);
    for (DrrMethod m : {DrrMethod::Exact, DrrMethod::Trilinear}) {
        DrrOptions full_opts;
        full_opts.method = m;
        full_opts.step_vox = 0.5;
        const ImageF full = render_drr_cpu(vol, view, full_opts);
        DrrOptions roi_opts = full_opts;
        roi_opts.roi = RectI{11, 7, 23, 17};
        const ImageF roi = render_drr_cpu(vol, view, roi_opts);
        ASSERT_EQ(roi.width, 23);
        ASSERT_EQ(roi.height, 17);
        for (int y = 0; y < 17; ++y)
            for (int x = 0; x < 23; ++x) EXPECT_EQ(roi.at(x, y), full.at(11 + x, 7 + y));
        // The render is the per-ray integral.
        for (int y = 0; y < 44; y += 7)
            for (int x = 0; x < 50; x += 5) {
                const glm::dvec3 e = view.pixel_to_world(x, y);
                const double want = m == DrrMethod::Exact ? integrate_ray_exact(vol, view.source_mm, e)
                                                          : integrate_ray_trilinear(vol, view.source_mm, e, 0.5);
                EXPECT_NEAR(full.at(x, y), want, 1e-5 * want + 1e-7);
            }
    }
    DrrOptions bad;
    bad.roi = RectI{40, 0, 11, 5};  // one column past the edge
    EXPECT_THROW(render_drr_cpu(vol, view, bad), UsageError);
}

TEST(DrrExact, ResultDoesNotDependOnThreadCount) {
    const GridGeometry grid = centred_grid({24, 20, 16}, {1.0, 1.0, 1.5});
    VolumeF v(grid, 0.0f);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 0.03f);
    for (float& x : v.voxels) x = u(rng);
    const MuVolume vol = make_mu_volume(v);
    const ViewGeometry view = ViewGeometry::make(small_cbct(64, 48, 1.0), 10.0);
    DrrOptions one;
    one.threads = 1;
    DrrOptions three;
    three.threads = 3;
    EXPECT_EQ(render_drr_cpu(vol, view, one).px, render_drr_cpu(vol, view, three).px);
}

TEST(DrrExact, EmptyVolumeRendersZeros) {
    const MuVolume vol = make_mu_volume(VolumeF(centred_grid({8, 8, 8}, glm::dvec3(1.0)), 0.0f));
    EXPECT_TRUE(vol.empty());
    const ImageF img = render_drr_cpu(vol, ViewGeometry::make(small_cbct(8, 8, 1.0), 0.0));
    for (float p : img.px) EXPECT_EQ(p, 0.0f);
}

TEST(MuVolume, NonZeroBoxIsTight) {
    VolumeF v(centred_grid({10, 9, 8}, glm::dvec3(1.0)), 0.0f);
    v.at(2, 7, 3) = 0.01f;
    v.at(6, 1, 5) = 0.02f;
    const MuVolume m = make_mu_volume(v);
    EXPECT_EQ(m.nz_min, (std::array<int, 3>{2, 1, 3}));
    EXPECT_EQ(m.nz_max, (std::array<int, 3>{6, 7, 5}));
    VolumeF bad = v;
    bad.at(0, 0, 0) = -0.01f;
    EXPECT_THROW(make_mu_volume(bad), UsageError);
    bad.at(0, 0, 0) = std::nanf("");
    EXPECT_THROW(make_mu_volume(bad), UsageError);
}

// Empty-space skipping (MuVolume::block_occupied, issue #15): a sparse volume gets a block map,
// and its DRRs are those of the full walk to rounding, for rays in every direction, rays along
// block planes and rays starting or ending inside empty blocks.
MuVolume sparse_blobs(int seed) {
    const GridGeometry grid = centred_grid({96, 80, 56}, {1.0, 1.25, 1.5});
    VolumeF v(grid, 0.0f);
    std::mt19937 rng{unsigned(seed)};
    std::uniform_int_distribution<int> x(4, 91), y(4, 75), z(4, 51);
    std::uniform_real_distribution<float> mu(0.005f, 0.05f);
    for (int b = 0; b < 6; ++b) {  // six blobs of 7^3 voxels with voxel-to-voxel variation
        const int cx = x(rng), cy = y(rng), cz = z(rng);
        for (int k = cz - 3; k <= cz + 3; ++k)
            for (int j = cy - 3; j <= cy + 3; ++j)
                for (int i = cx - 3; i <= cx + 3; ++i) v.at(i, j, k) = mu(rng);
    }
    return make_mu_volume(v);
}

MuVolume without_block_map(MuVolume m) {
    m.block_occupied.clear();
    m.blocks = {0, 0, 0};
    return m;
}

void expect_close(double got, double want, const std::string& what) {
    if (!(std::abs(got - want) <= 1e-12 * std::abs(want) + 1e-15)) ADD_FAILURE() << what << ": " << got << " vs " << want;
}

TEST(DrrExact, EmptyBlocksAreSkippedWithTheSameIntegral) {
    for (int seed : {1, 2, 3}) {
        const MuVolume skip = sparse_blobs(seed);
        ASSERT_FALSE(skip.block_occupied.empty()) << "a sparse volume must get a block map";
        const MuVolume full = without_block_map(skip);
        for (double angle : {0.0, 17.0, 45.0, 90.0, 133.0, 180.0, 271.5}) {
            const ViewGeometry view = ViewGeometry::make(small_cbct(96, 72, 1.0), angle);
            const ImageF a = render_drr_cpu(skip, view), b = render_drr_cpu(full, view);
            int lit = 0;
            for (std::size_t i = 0; i < a.px.size(); ++i) {
                lit += b.px[i] > 0.0f;
                if (!(std::abs(a.px[i] - b.px[i]) <= 2e-7f * b.px[i])) {
                    ADD_FAILURE() << "seed " << seed << " angle " << angle << " pixel " << i << ": " << a.px[i] << " vs " << b.px[i];
                    break;
                }
            }
            EXPECT_GT(lit, 50) << "the blobs must be seen";
        }
        // Single rays: along block planes (index 16k - 0.5), starting and ending inside empty
        // blocks, along each axis and obliquely.
        const GridGeometry& g = skip.mu.grid;
        std::mt19937 rng{unsigned(seed) + 100u};
        std::uniform_real_distribution<double> u(-0.6, 1.6);
        for (int r = 0; r < 400; ++r) {
            glm::dvec3 ia(u(rng) * 96, u(rng) * 80, u(rng) * 56), ib(u(rng) * 96, u(rng) * 80, u(rng) * 56);
            if (r % 4 == 1) ia.x = ib.x = 15.5;             // on the plane between blocks 0 and 1 in x
            if (r % 4 == 2) ia.y = ib.y = 31.5, ia.z = ib.z = 15.5;  // along an edge of blocks
            if (r % 4 == 3) ia = glm::dvec3(15.5, 15.5, 15.5), ib = glm::dvec3(47.5, 47.5, 47.5);  // through block corners
            const glm::dvec3 wa = g.index_to_world(ia), wb = g.index_to_world(ib);
            expect_close(integrate_ray_exact(skip, wa, wb), integrate_ray_exact(full, wa, wb), "ray " + std::to_string(r));
            expect_close(integrate_ray_exact(skip, wb, wa), integrate_ray_exact(full, wb, wa), "reversed ray " + std::to_string(r));
        }
    }
}

// Two voxel-aligned boxes far apart in a large empty grid: the skipped walk against the
// closed-form chords.
TEST(DrrExact, TwoDistantBoxesMatchTheirChordsWithSkipping) {
    const GridGeometry grid = centred_grid({128, 112, 64}, {1.0, 1.0, 1.0});
    AlignedBox a{grid, {10, 20, 30}, {17, 31, 37}, 0.03f}, b{grid, {90, 70, 12}, {101, 77, 49}, 0.02f};
    VolumeF v = a.volume();
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
        for (int j = b.lo[1]; j <= b.hi[1]; ++j)
            for (int i = b.lo[0]; i <= b.hi[0]; ++i) v.at(i, j, k) = b.mu;
    const MuVolume vol = make_mu_volume(v);
    ASSERT_FALSE(vol.block_occupied.empty());
    for (double angle : {0.0, 30.0, 90.0, 222.0}) {
        const ViewGeometry view = ViewGeometry::make(small_cbct(120, 80, 1.5), angle);
        const ImageF img = render_drr_cpu(vol, view);
        int hits = 0;
        for (int r = 0; r < view.rows; ++r)
            for (int c = 0; c < view.cols; ++c) {
                const glm::dvec3 s = view.source_mm, p = view.pixel_to_world(c, r);
                const double want = a.mu * chord_in_box(s, p, a.world_lo(), a.world_hi()) +
                                    b.mu * chord_in_box(s, p, b.world_lo(), b.world_hi());
                hits += want > 0.0;
                if (!(std::abs(img.at(c, r) - want) <= 1e-5 * want + 1e-7))
                    ADD_FAILURE() << "angle " << angle << " pixel " << c << "," << r << ": " << img.at(c, r) << " vs " << want;
            }
        EXPECT_GT(hits, 100);
    }
}

// Rays through block corners and along block edges (to within a few ulps), where the block walk
// takes two or three steps at one t: a run there is a point, not a voxel. The first version walked
// such runs and was off by up to a voxel's worth (19 711 of 300 000 such rays); none may differ.
TEST(DrrExact, RaysThroughBlockCornersAndEdgesAgreeWithTheFullWalk) {
    const GridGeometry grid = centred_grid({96, 96, 48}, glm::dvec3(1.0));
    VolumeF v(grid, 0.0f);
    std::mt19937 rng{3u};
    std::uniform_real_distribution<float> mu(0.001f, 0.05f);
    for (int k = 0; k < 48; ++k)  // every fifth block occupied, its voxels all different
        for (int j = 0; j < 96; ++j)
            for (int i = 0; i < 96; ++i)
                if ((i / 16 + 6 * (j / 16) + 36 * (k / 16)) % 5 == 0) v.at(i, j, k) = mu(rng);
    const MuVolume skip = make_mu_volume(v);
    ASSERT_FALSE(skip.block_occupied.empty());
    const MuVolume full = without_block_map(skip);
    std::uniform_int_distribution<int> plane_xy(1, 5), plane_z(1, 2);
    std::uniform_real_distribution<double> u(-1.0, 1.0), ulps(-3e-14, 3e-14);
    int bad = 0;
    for (int r = 0; r < 200000 && bad < 5; ++r) {
        const glm::dvec3 c(plane_xy(rng) * 16 - 0.5 + ulps(rng), plane_xy(rng) * 16 - 0.5 + ulps(rng),
                           (r % 2 ? plane_z(rng) * 16 - 0.5 : 20.3) + ulps(rng));
        glm::dvec3 d(u(rng), u(rng), r % 3 == 0 ? 0.0 : u(rng));
        if (r % 4 == 0) d = glm::dvec3(1.0, 1.0 + ulps(rng), 0.0);            // diagonal through an edge
        if (r % 4 == 1) d = glm::dvec3(1.0, -1.0 + ulps(rng), 1.0 + ulps(rng));  // ... through a corner
        const glm::dvec3 wa = grid.index_to_world(c - 200.0 * d), wb = grid.index_to_world(c + 200.0 * d);
        const double got = integrate_ray_exact(skip, wa, wb), want = integrate_ray_exact(full, wa, wb);
        if (!(std::abs(got - want) <= 1e-9 * std::abs(want) + 1e-10)) {
            ADD_FAILURE() << "ray " << r << ": " << got << " vs " << want;
            ++bad;
        }
    }
}

TEST(MuVolume, BlockMapOnlyWhereMostBlocksAreEmpty) {
    const GridGeometry grid = centred_grid({40, 36, 20}, glm::dvec3(1.0));  // 3 x 3 x 2 blocks of 16^3
    VolumeF sparse(grid, 0.0f);
    sparse.at(20, 35, 19) = 0.01f;  // block (1, 2, 1)
    sparse.at(0, 0, 0) = 0.02f;     // block (0, 0, 0)
    const MuVolume m = make_mu_volume(sparse);
    ASSERT_EQ(m.blocks, (std::array<int, 3>{3, 3, 2}));
    ASSERT_EQ(m.block_occupied.size(), 18u);
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) {
                const bool want = (i == 1 && j == 2 && k == 1) || (i == 0 && j == 0 && k == 0);
                EXPECT_EQ(m.block_occupied[std::size_t((k * 3 + j) * 3 + i)] != 0, want) << i << "," << j << "," << k;
            }
    // Most blocks occupied: walking every voxel is cheaper than skipping, so no map.
    const MuVolume dense = make_mu_volume(VolumeF(grid, 0.01f));
    EXPECT_TRUE(dense.block_occupied.empty());
}

TEST(Attenuation, HuToMu) {
    EXPECT_EQ(hu_to_mu(-1000.0f), 0.0f);
    EXPECT_EQ(hu_to_mu(-1500.0f), 0.0f);
    EXPECT_NEAR(hu_to_mu(0.0f), 0.0193, 1e-7);
    EXPECT_NEAR(hu_to_mu(1000.0f), 0.0386, 1e-7);
    EXPECT_NEAR(hu_to_mu(-800.0f, 0.02), 0.004, 1e-8);  // lung is not erased
    VolumeF hu(centred_grid({3, 1, 1}, glm::dvec3(1.0)), 0.0f);
    hu.voxels = {-1000.0f, 0.0f, 500.0f};
    const VolumeF mu = hu_volume_to_mu(hu, 0.02);
    EXPECT_EQ(mu.voxels[0], 0.0f);
    EXPECT_NEAR(mu.voxels[1], 0.02, 1e-8);
    EXPECT_NEAR(mu.voxels[2], 0.03, 1e-8);
}

}  // namespace
}  // namespace lt
