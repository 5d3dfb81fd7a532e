// Where the anatomy breathes (renderer/breathing_region.h) on an analytic thorax: air around a
// body, two lungs with a vessel through one, a mediastinum and a spine between them. The lungs,
// the vessel and a margin are in the region; the chest wall, the mediastinum, the spine and the
// air around the body are not. The breathing volume (renderer/scene.h) holds nothing outside.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/attenuation.h"
#include "renderer/breathing_region.h"
#include "renderer/scene.h"

namespace lt {
namespace {

constexpr double kMuW = 0.0193;

// 1 mm voxels, 160 x 120 x 80, centred on the origin.
struct Thorax {
    VolumeF hu;
    std::size_t at(double x, double y, double z) const {
        const glm::dvec3 ijk = hu.grid.world_to_index(glm::dvec3(x, y, z));
        const int i = int(std::lround(ijk.x)), j = int(std::lround(ijk.y)), k = int(std::lround(ijk.z));
        if (i < 0 || j < 0 || k < 0 || i >= hu.grid.size[0] || j >= hu.grid.size[1] || k >= hu.grid.size[2]) {
            ADD_FAILURE() << "the test asks outside its grid: " << x << " " << y << " " << z;
            return 0;
        }
        return (std::size_t(k) * std::size_t(hu.grid.size[1]) + std::size_t(j)) * std::size_t(hu.grid.size[0]) + std::size_t(i);
    }
};

// Body: ellipse 78 x 50 mm (soft, 40 HU); lungs: ellipsoids 22 x 30 x 20 mm at x = -45 and +45
// (-800 HU), the left one crossed by a vessel 4 mm across along z (40 HU); spine: a 12 mm bone
// box at x = 0, y = 30 (700 HU). The mediastinum is the 46 mm of soft tissue between the lungs.
// lungs_reach_the_border: a CT cropped through the lungs (the body fills the slice, the lungs run
// out of its sides).
Thorax make_thorax(bool lungs_reach_the_border = false) {
    Thorax t;
    t.hu.grid.size = {160, 120, 80};
    t.hu.grid.spacing_mm = {1.0, 1.0, 1.0};
    t.hu.grid.origin_mm = {-79.5, -59.5, -39.5};
    t.hu.voxels.assign(t.hu.grid.voxel_count(), -1000.0f);
    for (int k = 0; k < 80; ++k)
        for (int j = 0; j < 120; ++j)
            for (int i = 0; i < 160; ++i) {
                const glm::dvec3 p = t.hu.grid.index_to_world(glm::dvec3(i, j, k));
                float v = -1000.0f;
                if (std::hypot(p.x / 78.0, p.y / 50.0) <= 1.0 || lungs_reach_the_border) v = 40.0f;
                for (const double cx : {-45.0, 45.0}) {
                    const double ax = lungs_reach_the_border ? 60.0 : 22.0;  // cropped: past x = +-80
                    if (std::hypot((p.x - cx) / ax, p.y / 30.0, p.z / 20.0) <= 1.0 &&
                        (!lungs_reach_the_border || std::abs(p.x) >= 23.0))
                        v = -800.0f;
                }
                if (std::hypot(p.x + 45.0, p.y - 5.0) <= 2.0 && std::abs(p.z) < 15.0) v = 40.0f;  // the vessel
                if (std::abs(p.x) <= 6.0 && std::abs(p.y - 30.0) <= 6.0) v = 700.0f;              // the spine
                t.hu.voxels[(std::size_t(k) * 120 + std::size_t(j)) * 160 + std::size_t(i)] = v;
            }
    return t;
}

VolumeF mu_of(const VolumeF& hu) { return hu_volume_to_mu(hu, kMuW); }

TEST(BreathingRegion, TheLungsWithTheirVesselsBreatheTheWallMediastinumAndSpineDoNot) {
    const Thorax t = make_thorax();
    const std::vector<std::uint8_t> r = breathing_region(mu_of(t.hu), kMuW);
    ASSERT_EQ(r.size(), t.hu.voxels.size());
    EXPECT_EQ(r[t.at(-45, 0, 0)], 1);   // a lung's centre
    EXPECT_EQ(r[t.at(45, 10, -10)], 1); // the other lung
    EXPECT_EQ(r[t.at(-45, 5, 0)], 1);   // the vessel inside the lung (closed)
    EXPECT_EQ(r[t.at(-45, 5, 10)], 1);
    EXPECT_EQ(r[t.at(-68.5, 0, 0)], 1); // 1.5 mm outside the lung's edge (x = -67): the margin
    EXPECT_EQ(r[t.at(0, 0, 0)], 0);     // the mediastinum's middle, 23 mm from either lung
    EXPECT_EQ(r[t.at(0, 30, 0)], 0);    // the spine
    EXPECT_EQ(r[t.at(-75, 0, 0)], 0);   // the chest wall, 8 mm outside the lung
    EXPECT_EQ(r[t.at(0, -45, 0)], 0);   // the anterior wall
    EXPECT_EQ(r[t.at(-78, -58, 0)], 0); // the air around the body
    EXPECT_EQ(r[t.at(-45, 0, 28)], 0);  // 8 mm above the lung's apex (z = 20): beyond the margin on 2 mm voxels
    // On its coarse grid (2 mm) the same answers at the same places.
    BreathingRegionOptions fine;
    fine.coarse_mm = 1.0;
    const std::vector<std::uint8_t> rf = breathing_region(mu_of(t.hu), kMuW, fine);
    for (const glm::dvec3 p : {glm::dvec3(-45, 0, 0), glm::dvec3(-45, 5, 0), glm::dvec3(0, 0, 0), glm::dvec3(-75, 0, 0),
                               glm::dvec3(0, 30, 0), glm::dvec3(-78, -58, 0)})
        EXPECT_EQ(rf[t.at(p.x, p.y, p.z)], r[t.at(p.x, p.y, p.z)]) << p.x << " " << p.y << " " << p.z;
}

TEST(BreathingRegion, OnlyWhatLiesInsideBreathesLessItsBone) {
    const Thorax t = make_thorax();
    VolumeU8 label;
    label.grid = t.hu.grid;
    label.voxels.assign(t.hu.voxels.size(), 0);
    label.voxels[t.at(45, 0, 0)] = 1;  // a tumour in the right lung
    const Scene s = make_scene(t.hu, label, kMuW, true);
    const VolumeF& tf = s.tumor_free.mu;
    const VolumeF& moving = s.breathing.mu;
    // Outside: nothing breathes (wall, mediastinum, spine); inside, the lung and its vessel whole.
    for (const glm::dvec3 p : {glm::dvec3(-75, 0, 0), glm::dvec3(0, 0, 0), glm::dvec3(0, -45, 0), glm::dvec3(0, 30, 0)})
        EXPECT_FLOAT_EQ(moving.voxels[t.at(p.x, p.y, p.z)], 0.0f) << p.x << " " << p.y;
    for (const glm::dvec3 p : {glm::dvec3(-45, 0, 0), glm::dvec3(-45, 5, 0), glm::dvec3(45, 10, -10)})
        EXPECT_FLOAT_EQ(moving.voxels[t.at(p.x, p.y, p.z)], tf.voxels[t.at(p.x, p.y, p.z)]) << p.x << " " << p.y;
    EXPECT_GT(moving.voxels[t.at(-45, 0, 0)], 0.0f);
    // Without the region (make_breathing_volume alone): all but the spine's excess breathes.
    const MuVolume all = make_breathing_volume(s.tumor_free, kMuW);
    EXPECT_FLOAT_EQ(all.mu.voxels[t.at(-75, 0, 0)], tf.voxels[t.at(-75, 0, 0)]);
    EXPECT_GT(all.mu.voxels[t.at(0, 30, 0)], 0.0f);
    EXPECT_LT(all.mu.voxels[t.at(0, 30, 0)], tf.voxels[t.at(0, 30, 0)]);
}

TEST(BreathingRegion, ACtCroppedThroughTheLungsFallsBackToMovingAllButTheBone) {
    // The lungs run out of every slice's border: they cannot be told from the air around.
    const Thorax t = make_thorax(true);
    VolumeU8 label;
    label.grid = t.hu.grid;
    label.voxels.assign(t.hu.voxels.size(), 0);
    label.voxels[t.at(45, 0, 0)] = 1;
    const Scene s = make_scene(t.hu, label, kMuW, true);
    EXPECT_TRUE(breathing_region_of(s.tumor_free, label, kMuW).empty());
    // The mediastinum breathes, as before the region; the spine's excess does not.
    EXPECT_FLOAT_EQ(s.breathing.mu.voxels[t.at(0, 0, 0)], s.tumor_free.mu.voxels[t.at(0, 0, 0)]);
    EXPECT_LT(s.breathing.mu.voxels[t.at(0, 30, 0)], s.tumor_free.mu.voxels[t.at(0, 30, 0)]);
}

}  // namespace
}  // namespace lt
