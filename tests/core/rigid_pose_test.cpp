// The rigid pose's conventions against closed forms: right-handed rotations, x first then y
// then z, about the isocentre, then the shift; a posed grid puts every voxel where the pose
// takes it.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rigid_pose.h"

namespace lt {
namespace {

double dist(const glm::dvec3& a, const glm::dvec3& b) { return glm::length(a - b); }

TEST(RigidPose, RotationsAreRightHandedAboutEachAxis) {
    // A quarter turn about z takes +x to +y, about x takes +y to +z, about y takes +z to +x.
    EXPECT_TRUE(dist(rotation_xyz_deg({0, 0, 90}) * glm::dvec3(1, 0, 0), {0, 1, 0}) < 1e-12);
    EXPECT_TRUE(dist(rotation_xyz_deg({90, 0, 0}) * glm::dvec3(0, 1, 0), {0, 0, 1}) < 1e-12);
    EXPECT_TRUE(dist(rotation_xyz_deg({0, 90, 0}) * glm::dvec3(0, 0, 1), {1, 0, 0}) < 1e-12);
}

TEST(RigidPose, TheXRotationComesFirst) {
    // x then z: +y -> +z (x) -> +z (z leaves it). z then x would give -x -> -x.
    EXPECT_TRUE(dist(rotation_xyz_deg({90, 0, 90}) * glm::dvec3(0, 1, 0), {0, 0, 1}) < 1e-12);
}

TEST(RigidPose, RotatesAboutTheIsocentreThenShifts) {
    RigidPose p;
    p.isocenter_mm = {10, 20, 30};
    p.rotation_deg = {0, 0, 90};
    p.shift_mm = {1, 2, 3};
    EXPECT_TRUE(dist(p.to_room(p.isocenter_mm), p.isocenter_mm + p.shift_mm) < 1e-12);
    // 5 mm along +x from the isocentre ends 5 mm along +y from it, then shifted.
    EXPECT_TRUE(dist(p.to_room({15, 20, 30}), glm::dvec3(10, 25, 30) + p.shift_mm) < 1e-12);
    EXPECT_FALSE(p.is_identity());
    EXPECT_TRUE(RigidPose{}.is_identity());
}

TEST(RigidPose, APosedGridPutsEveryVoxelWhereThePoseTakesIt) {
    GridGeometry g;
    g.size = {7, 5, 3};
    g.origin_mm = {-40, 12, -7};
    g.spacing_mm = {0.9, 1.3, 2.5};
    g.direction = rotation_xyz_deg({3, -20, 7});  // an oblique CT, not only the identity
    RigidPose p;
    p.isocenter_mm = {-20, 30, 5};
    p.rotation_deg = {1.5, -2.0, 0.7};
    p.shift_mm = {2, -3, 4};
    const GridGeometry q = posed_grid(g, p);
    EXPECT_EQ(q.size, g.size);
    EXPECT_TRUE(dist(q.spacing_mm, g.spacing_mm) < 1e-15);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 7; ++i) {
                const glm::dvec3 ijk(i, j, k);
                EXPECT_TRUE(dist(q.index_to_world(ijk), p.to_room(g.index_to_world(ijk))) < 1e-9);
                EXPECT_TRUE(dist(q.world_to_index(q.index_to_world(ijk)), ijk) < 1e-9);  // still orthonormal
            }
}

}  // namespace
}  // namespace lt
