// The phantom's solids, painting and anatomy, against analytic values.
#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "sim/phantom_shapes.h"
#include "sim/phantom_thorax.h"
#include "sim/rng.h"

using namespace lt;
using namespace lt::sim;

namespace {

GridGeometry cube_grid(int n, double spacing, glm::dvec3 centre) {
    GridGeometry g;
    g.size = {n, n, n};
    g.spacing_mm = glm::dvec3(spacing);
    g.origin_mm = centre - 0.5 * (n - 1) * spacing;
    return g;
}

GridGeometry small_ct_grid(double iso_z) {
    GridGeometry g;
    g.size = {96, 96, 48};
    g.spacing_mm = {4.8, 4.8, 6.6};
    g.origin_mm = glm::dvec3(0, 10, iso_z) - 0.5 * glm::dvec3(95, 95, 47) * g.spacing_mm;
    return g;
}

}  // namespace

TEST(SimShapes, PaintedSphereHasAnalyticVolume) {
    const double r = 7.3, s = 1.0;
    VolumeF v(cube_grid(24, s, {0.2, -0.1, 0.3}), 0.0f);
    paint(v, *sphere({0.2, -0.1, 0.3}, r), constant_hu(1.0));
    double sum = 0.0;
    for (float x : v.voxels) sum += x;
    const double expect = 4.0 / 3.0 * M_PI * r * r * r;
    const double rel = std::abs(sum * s * s * s - expect) / expect;
    if (!(rel < 0.005)) ADD_FAILURE() << "volume " << sum << " vs " << expect;
}

TEST(SimShapes, PaintBlendsPartialVolumes) {
    // A face 1/6 voxel beyond the centre covers 2/3 of the voxel (exactly representable by
    // the 3 sub-samples per axis): the voxel gets 2/3 of the new material.
    GridGeometry g = cube_grid(3, 1.0, {0, 0, 0});
    VolumeF v(g, -1000.0f);
    paint(v, *box({-5, -5, -5}, {1.0 / 6.0, 5, 5}), constant_hu(0.0));
    if (!(std::abs(v.at(1, 1, 1) - (-1000.0f / 3.0f)) < 1e-3f)) ADD_FAILURE() << v.at(1, 1, 1);
    EXPECT_FLOAT_EQ(v.at(0, 1, 1), 0.0f);
    EXPECT_FLOAT_EQ(v.at(2, 1, 1), -1000.0f);
}

TEST(SimShapes, FieldsAreDistanceBounds) {
    // 1-Lipschitz bounds: |f| never exceeds the true distance to the surface.
    const auto e = ellipsoid({0, 0, 0}, {30, 10, 20});
    const auto c = capsule({0, 0, 0}, {10, 0, 0}, 2.0);
    EXPECT_NEAR(c->field({5, 5, 0}), 3.0, 1e-12);
    EXPECT_NEAR(c->field({14, 0, 0}), 2.0, 1e-12);
    Rng rng(3);
    for (int i = 0; i < 2000; ++i) {
        const glm::dvec3 p(rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-40, 40));
        const glm::dvec3 q(rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-40, 40));
        const double lip = std::abs(e->field(p) - e->field(q)) / glm::length(p - q);
        if (!(lip <= 1.0 + 1e-9)) ADD_FAILURE() << "Lipschitz " << lip;
    }
}

TEST(SimTumor, ChordOfSphereAndOfOverlappingUnion) {
    Tumor t;
    t.spheres = {{{0, 0, 0}, 10.0}};
    // Ray at distance 6 from the centre: chord 2·sqrt(100 − 36) = 16.
    EXPECT_NEAR(t.chord_mm({-50, 6, 0}, {1, 0, 0}, 100.0), 16.0, 1e-9);
    EXPECT_NEAR(t.chord_mm({-50, 6, 0}, {1, 0, 0}, 50.0), 8.0, 1e-9);  // stops at the centre plane
    // Two overlapping spheres: the union's chord counts the overlap once.
    t.spheres = {{{0, 0, 0}, 10.0}, {{12, 0, 0}, 6.0}};
    EXPECT_NEAR(t.chord_mm({-50, 0, 0}, {1, 0, 0}, 200.0), 28.0, 1e-9);  // [-10, 18]
    // Brute force along an oblique ray.
    const glm::dvec3 o(-40, -3, 2), d = glm::normalize(glm::dvec3(1, 0.1, -0.05));
    double brute = 0.0;
    const double h = 1e-3;
    for (double s = 0.5 * h; s < 100.0; s += h) brute += t.inside(o + s * d) ? h : 0.0;
    EXPECT_NEAR(t.chord_mm(o, d, 100.0), brute, 2e-3);
}

TEST(SimTumor, LobulatedTumourSizeAndCentroid) {
    const glm::dvec3 c(-75, 35, -25);
    const Tumor t = make_tumor(c, 25.0, 30.0, 5);
    EXPECT_EQ(t.spheres.size(), 5u);
    // Extent about the diameter; centroid near the nominal centre; volume between the
    // central sphere's and the bounding sphere's.
    for (int a = 0; a < 3; ++a) {
        EXPECT_LE(t.bounds.hi[a] - t.bounds.lo[a], 25.0 + 1e-9);
        EXPECT_GE(t.bounds.hi[a] - t.bounds.lo[a], 20.0);
    }
    EXPECT_LT(glm::length(t.centroid_mm - c), 4.0);
    EXPECT_GT(t.volume_mm3, 4.0 / 3.0 * M_PI * 1000.0);
    EXPECT_LT(t.volume_mm3, 4.0 / 3.0 * M_PI * 12.5 * 12.5 * 12.5);
    const Tumor again = make_tumor(c, 25.0, 30.0, 5), other = make_tumor(c, 25.0, 30.0, 6);
    EXPECT_EQ(again.centroid_mm, t.centroid_mm);
    EXPECT_NE(other.centroid_mm, t.centroid_mm);
}

TEST(SimPhantom, AnatomyHasPlausibleHuAndTheTumourSitsInLung) {
    PhantomParams p;
    p.seed = 7;
    p.tumor_lobe = "rll";
    p.tumor_diameter_mm = 30.0;
    const GridGeometry g = small_ct_grid(-25.0);
    const Phantom ph = build_phantom(p, g);
    auto hu_at = [&](const VolumeF& v, glm::dvec3 w) {
        const glm::dvec3 ijk = glm::round(g.world_to_index(w));
        return v.at(int(ijk.x), int(ijk.y), int(ijk.z));
    };
    const glm::dvec3 tc = ph.tumor.centroid_mm;
    EXPECT_LT(hu_at(ph.static_hu, tc), -600.0f);  // the tumour-free CT holds lung there
    EXPECT_GT(hu_at(ph.ct_hu, tc), -100.0f);      // the planning CT holds the tumour
    EXPECT_GT(ph.lung_hu_at_tumor, -950.0);
    EXPECT_LT(ph.lung_hu_at_tumor, -700.0);
    EXPECT_EQ(hu_at(ph.ct_hu, {-220, -200, -25}), -1000.0f);  // air in front of the patient
    EXPECT_GT(hu_at(ph.ct_hu, {0, 45, -25 + 0.0}), 100.0f);     // vertebral body (bone)
    EXPECT_GT(hu_at(ph.ct_hu, {0, -30, -25}), -120.0f);         // heart / mediastinum: soft tissue
    // Label: 1 inside the tumour, volume within the partial-volume error of the grid.
    int n = 0;
    for (auto v : ph.label.voxels) n += v != 0;
    const double vox = g.spacing_mm.x * g.spacing_mm.y * g.spacing_mm.z;
    const double rel = std::abs(n * vox - ph.tumor.volume_mm3) / ph.tumor.volume_mm3;
    if (!(rel < 0.35)) ADD_FAILURE() << "label volume " << n * vox << " vs " << ph.tumor.volume_mm3;
    // Outside the tumour's box, the CT is exactly the tumour-free anatomy.
    std::size_t differ = 0;
    for (std::size_t i = 0; i < ph.ct_hu.voxels.size(); ++i) differ += ph.ct_hu.voxels[i] != ph.static_hu.voxels[i];
    EXPECT_GT(differ, 0u);
    EXPECT_LT(differ, std::size_t(4 * n + 200));
    // Integer HU (written as int16 without loss).
    for (std::size_t i = 0; i < ph.ct_hu.voxels.size(); i += 997)
        EXPECT_EQ(ph.ct_hu.voxels[i], std::round(ph.ct_hu.voxels[i]));
}

TEST(SimPhantom, DeterministicFromTheSeed) {
    PhantomParams p;
    p.seed = 11;
    const GridGeometry g = small_ct_grid(0.0);
    const Phantom a = build_phantom(p, g), b = build_phantom(p, g);
    EXPECT_TRUE(a.ct_hu.voxels == b.ct_hu.voxels);
    EXPECT_TRUE(a.label.voxels == b.label.voxels);
    p.seed = 12;
    const Phantom c = build_phantom(p, g);
    EXPECT_FALSE(a.ct_hu.voxels == c.ct_hu.voxels);
}

TEST(SimPhantom, TumourOutsideTheLungsIsRefused) {
    PhantomParams p;
    p.tumor_centre_mm = glm::dvec3(0, 45, 0);  // inside the vertebral body
    EXPECT_THROW(build_phantom(p, small_ct_grid(0.0)), UsageError);
    EXPECT_THROW(lobe_centre_mm("liver"), UsageError);
}

// What the tumour displaced moves with it: inside its volume the tumour-free anatomy is lung
// parenchyma, like the lung around it. A vessel left there would be hidden in the planning
// CT yet appear behind the moving tumour (a residual no tracker can predict). The default
// clinical tumour (rll, seed 1) has hilar vessels running through its volume.
TEST(SimPhantom, TumourFreeAnatomyInsideTheTumourIsLungParenchyma) {
    PhantomParams p;
    p.seed = 1;
    GridGeometry g;  // clinical spacing, cropped around the tumour
    g.size = {64, 64, 40};
    g.spacing_mm = {0.9, 0.9, 1.6};
    g.origin_mm = glm::round(lobe_centre_mm(p.tumor_lobe)) - 0.5 * glm::dvec3(63, 63, 39) * g.spacing_mm;
    const Phantom ph = build_phantom(p, g);
    // Lung: -845 HU, +-60 texture, +-45 gravity gradient, 8 HU CT noise; vessels are 40 HU.
    // Whole voxels only: boundary voxels keep their partial-volume share of what is outside.
    auto whole_voxel_inside = [&](int i, int j, int k) {
        for (int c = 0; c < 8; ++c) {
            const glm::dvec3 off((c & 1) ? 0.5 : -0.5, (c & 2) ? 0.5 : -0.5, (c & 4) ? 0.5 : -0.5);
            if (!ph.tumor.inside(g.index_to_world(glm::dvec3(i, j, k) + off))) return false;
        }
        return true;
    };
    int inside = 0, dense = 0;
    double sum = 0.0;
    for (int k = 0; k < g.size[2]; ++k)
        for (int j = 0; j < g.size[1]; ++j)
            for (int i = 0; i < g.size[0]; ++i)
                if (whole_voxel_inside(i, j, k)) {
                    const float v = ph.static_hu.at(i, j, k);
                    ++inside;
                    sum += v;
                    dense += v > -650.0f;
                }
    ASSERT_GT(inside, 1000);  // 2793 whole voxels in the 25 mm tumour
    if (!(dense * 100 < inside)) ADD_FAILURE() << dense << " of " << inside << " voxels inside the tumour are denser than lung";
    const double mean = sum / inside;
    if (!(mean < -780.0 && mean > -920.0)) ADD_FAILURE() << "mean tumour-free HU inside the tumour " << mean;
    if (!(ph.lung_hu_at_tumor < -780.0)) ADD_FAILURE() << "lung_hu_at_tumor " << ph.lung_hu_at_tumor;
}
