// Tumour-free / tumour-only volumes and the scene built from CT + label.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/errors.h"
#include "renderer/attenuation.h"
#include "renderer/drr_cpu.h"
#include "renderer/scene.h"
#include "core/rigid_pose.h"
#include "tests/renderer/drr_test_util.h"

namespace lt {
namespace {

using test::centred_grid;

// Soft tissue body with a lung block (textured -850/-750 HU), a tumour sphere inside the
// lung and a rib (700 HU) touching the tumour's shell: the rib and the air must not count.
struct Phantom {
    VolumeF hu;
    VolumeU8 label;
    glm::dvec3 tumor_centre{2.0, -1.0, 1.5};
    double tumor_r = 6.0;
};

Phantom make_phantom() {
    Phantom p;
    const GridGeometry g = centred_grid({40, 36, 30}, {1.0, 1.0, 1.5});
    p.hu = VolumeF(g, 0.0f);
    p.label = VolumeU8(g, 0);
    for (int k = 0; k < 30; ++k)
        for (int j = 0; j < 36; ++j)
            for (int i = 0; i < 40; ++i) {
                const glm::dvec3 x = g.index_to_world(glm::dvec3(i, j, k));
                float v = 0.0f;
                if (std::abs(x.x) < 15 && std::abs(x.y) < 14 && std::abs(x.z) < 18) v = (i + j + k) % 2 ? -850.0f : -750.0f;
                if (std::abs(x.y - 7.5) < 1.0 && std::abs(x.z - 1.5) < 3) v = 700.0f;  // rib across the lung
                if (i == 0) v = -1000.0f;                                              // air column far away
                if (glm::length(x - p.tumor_centre) < p.tumor_r) {
                    v = 30.0f;
                    p.label.at(i, j, k) = 1;
                }
                p.hu.at(i, j, k) = v;
            }
    return p;
}

// Brute-force shell mean: label-free voxels within 5 mm of a label voxel, HU in [-950, -400].
double brute_force_fill(const Phantom& p) {
    const GridGeometry& g = p.hu.grid;
    std::vector<glm::dvec3> tumor_voxels;
    for (int k = 0; k < g.size[2]; ++k)
        for (int j = 0; j < g.size[1]; ++j)
            for (int i = 0; i < g.size[0]; ++i)
                if (p.label.at(i, j, k)) tumor_voxels.push_back(g.index_to_world(glm::dvec3(i, j, k)));
    double sum = 0.0;
    int n = 0;
    for (int k = 0; k < g.size[2]; ++k)
        for (int j = 0; j < g.size[1]; ++j)
            for (int i = 0; i < g.size[0]; ++i) {
                if (p.label.at(i, j, k)) continue;
                const float v = p.hu.at(i, j, k);
                if (v < -950.0f || v > -400.0f) continue;
                const glm::dvec3 x = g.index_to_world(glm::dvec3(i, j, k));
                bool near = false;
                for (const glm::dvec3& t : tumor_voxels)
                    if (glm::length(t - x) <= 5.0) {
                        near = true;
                        break;
                    }
                if (near) {
                    sum += v;
                    ++n;
                }
            }
    return n ? sum / n : std::nan("");
}

TEST(Scene, TumourFreeFillIsSurroundingLungNotAir) {
    const Phantom p = make_phantom();
    const double want = brute_force_fill(p);
    ASSERT_TRUE(want > -950.0 && want < -400.0);
    const float fill = tumor_fill_hu(p.hu, p.label);
    EXPECT_NEAR(fill, want, 1e-3);
    const VolumeF free_hu = make_tumor_free_hu(p.hu, p.label);
    int labelled = 0;
    for (std::size_t v = 0; v < free_hu.voxels.size(); ++v) {
        if (p.label.voxels[v]) {
            ++labelled;
            EXPECT_EQ(free_hu.voxels[v], fill);
        } else {
            EXPECT_EQ(free_hu.voxels[v], p.hu.voxels[v]);
        }
    }
    EXPECT_GT(labelled, 300);
}

TEST(Scene, FallbackWhenNoLungAroundTumour) {
    Phantom p = make_phantom();
    for (float& v : p.hu.voxels)
        if (v < -400.0f && v > -950.0f) v = 40.0f;  // everything soft tissue
    EXPECT_EQ(tumor_fill_hu(p.hu, p.label), -800.0f);
}

TEST(Scene, TumourOnlyKeepsOnlyTheLabel) {
    const Phantom p = make_phantom();
    const VolumeF only = make_tumor_only_hu(p.hu, p.label);
    for (std::size_t v = 0; v < only.voxels.size(); ++v)
        EXPECT_EQ(only.voxels[v], p.label.voxels[v] ? p.hu.voxels[v] : -1000.0f);
}

TEST(Scene, BoxCentroidAndVolumes) {
    const Phantom p = make_phantom();
    const Scene s = make_scene(p.hu, p.label, 0.02);
    // Centroid of a voxelised sphere: close to its centre (symmetric up to voxel quantisation).
    EXPECT_LT(glm::length(s.tumor_centroid_mm - p.tumor_centre), 0.3);
    // Box: voxels whose centres lie within the radius.
    const GridGeometry& g = p.hu.grid;
    for (int a = 0; a < 3; ++a) {
        const double lo = g.world_to_index(p.tumor_centre - glm::dvec3(p.tumor_r))[a];
        const double hi = g.world_to_index(p.tumor_centre + glm::dvec3(p.tumor_r))[a];
        EXPECT_EQ(s.tumor_min[a], int(std::ceil(lo)));
        EXPECT_EQ(s.tumor_max[a], int(std::floor(hi)));
    }
    // Tumour-only mu is non-zero exactly on the label: its box is the label's.
    EXPECT_EQ(s.tumor_only.nz_min, s.tumor_min);
    EXPECT_EQ(s.tumor_only.nz_max, s.tumor_max);
    // mu conversion with the given mu_water; tumour-free has lung mu inside the label.
    const float fill = tumor_fill_hu(p.hu, p.label);
    const std::size_t c = p.hu.index(s.tumor_min[0] + 3, (s.tumor_min[1] + s.tumor_max[1]) / 2, (s.tumor_min[2] + s.tumor_max[2]) / 2);
    ASSERT_TRUE(p.label.voxels[c]);
    EXPECT_NEAR(s.full.mu.voxels[c], 0.02 * 1.030, 1e-7);
    EXPECT_NEAR(s.tumor_free.mu.voxels[c], 0.02 * (1.0 + fill / 1000.0), 1e-7);
    EXPECT_GT(s.tumor_free.mu.voxels[c], 0.0f);
    EXPECT_NEAR(s.tumor_only.mu.voxels[c], 0.02 * 1.030, 1e-7);
    EXPECT_EQ(&s.volume(DrrMode::TumorFree), &s.tumor_free);
    EXPECT_EQ(&s.volume(DrrMode::TumorOnly), &s.tumor_only);
    EXPECT_EQ(&s.volume(DrrMode::Full), &s.full);
}

TEST(Scene, EmptyOrMismatchedLabelIsRefused) {
    const Phantom p = make_phantom();
    const VolumeU8 empty(p.hu.grid, 0);
    EXPECT_THROW(make_tumor_free_hu(p.hu, empty), UsageError);
    EXPECT_THROW(make_scene(p.hu, empty), UsageError);
    const VolumeU8 other(centred_grid({10, 10, 10}, glm::dvec3(1.0)), 1);
    EXPECT_THROW(make_tumor_only_hu(p.hu, other), UsageError);
    EXPECT_THROW(make_scene(p.hu, other), UsageError);
}

}  // namespace
}  // namespace lt

namespace lt {
namespace {

// make_tracking_scene (issue #15) holds make_scene's values where it keeps voxels, zero is
// what make_scene has where it does not, and every DRR the tracker asks for is bit for bit the
// same; the full-CT volume is not built and refuses to be projected.
void expect_same_drrs(const Scene& whole, const Scene& lean, const CbctGeometry& g) {
    for (double angle : {0.0, 37.0, 90.0, 211.0}) {
        const ViewGeometry view = ViewGeometry::make(g, angle);
        for (DrrMethod method : {DrrMethod::Exact, DrrMethod::Trilinear}) {
            DrrOptions o;
            o.method = method;
            o.step_vox = 0.5;
            for (DrrMode mode : {DrrMode::TumorFree, DrrMode::TumorOnly}) {
                const ImageF a = render_drr_cpu(whole.volume(mode), view, o), b = render_drr_cpu(lean.volume(mode), view, o);
                ASSERT_EQ(a.px.size(), b.px.size());
                std::size_t differ = 0, nonzero = 0;
                for (std::size_t i = 0; i < a.px.size(); ++i) {
                    differ += a.px[i] != b.px[i];
                    nonzero += a.px[i] != 0.0f;
                }
                EXPECT_EQ(differ, 0u) << "angle " << angle << " method " << to_string(method);
                EXPECT_GT(nonzero, 0u);
            }
        }
    }
}

void expect_lean_scene_matches(const VolumeF& hu, const VolumeU8& label) {
    const Scene whole = make_scene(hu, label, 0.02), lean = make_tracking_scene(hu, label, 0.02);
    EXPECT_EQ(lean.tumor_min, whole.tumor_min);
    EXPECT_EQ(lean.tumor_max, whole.tumor_max);
    EXPECT_EQ(lean.tumor_centroid_mm, whole.tumor_centroid_mm);
    EXPECT_EQ(lean.tumor_free.nz_min, whole.tumor_free.nz_min);
    EXPECT_EQ(lean.tumor_free.nz_max, whole.tumor_free.nz_max);
    EXPECT_EQ(lean.tumor_free.mu.voxels, whole.tumor_free.mu.voxels);
    EXPECT_EQ(lean.tumor_only.nz_min, whole.tumor_only.nz_min);
    EXPECT_EQ(lean.tumor_only.nz_max, whole.tumor_only.nz_max);
    const MuVolume& t = lean.tumor_only;
    ASSERT_TRUE(t.built());
    EXPECT_LT(t.mu.voxels.size(), whole.tumor_only.mu.voxels.size());
    const auto& n = hu.grid.size;
    std::size_t kept = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const bool in = i >= t.kept_min[0] && j >= t.kept_min[1] && k >= t.kept_min[2] &&
                                i < t.kept_min[0] + t.kept_size[0] && j < t.kept_min[1] + t.kept_size[1] &&
                                k < t.kept_min[2] + t.kept_size[2];
                const float w = whole.tumor_only.mu.at(i, j, k);
                if (in) {
                    ++kept;
                    if (!(*t.voxel(i, j, k) == w)) ADD_FAILURE() << "voxel " << i << "," << j << "," << k;
                } else if (w != 0.0f) {
                    ADD_FAILURE() << "non-zero voxel outside the kept box " << i << "," << j << "," << k;
                }
            }
    EXPECT_EQ(kept, t.mu.voxels.size());
    EXPECT_FALSE(lean.full.built());
    EXPECT_EQ(lean.full.mu.grid.size, hu.grid.size);
    const CbctGeometry g = test::small_cbct(48, 40, 2.0);
    EXPECT_THROW(render_drr_cpu(lean.full, ViewGeometry::make(g, 0.0), {}), std::logic_error);
    expect_same_drrs(whole, lean, g);
}

// A setup pose moves the CT's grid, not its voxels (core/rigid_pose.h): the scene made before it,
// placed on the moved grid, is the scene made after it (the tracker keeps its volumes, issue #15).
TEST(Scene, APlacedSceneIsTheSceneOfThePosedCt) {
    const Phantom p = make_phantom();
    RigidPose pose;
    pose.shift_mm = {3.0, -2.0, 1.5};
    pose.rotation_deg = {2.0, -1.0, 3.0};
    pose.isocenter_mm = {1.0, 0.5, -2.0};
    VolumeF hu = p.hu;
    VolumeU8 label = p.label;
    hu.grid = label.grid = posed_grid(p.hu.grid, pose);
    const Scene direct = make_tracking_scene(hu, label, 0.02);
    const Scene placed = placed_scene(make_tracking_scene(p.hu, p.label, 0.02), hu, label);
    EXPECT_LT(glm::length(placed.tumor_centroid_mm - direct.tumor_centroid_mm), 1e-9);
    EXPECT_GT(glm::length(placed.tumor_centroid_mm - make_scene(p.hu, p.label, 0.02).tumor_centroid_mm), 1.0);
    const CbctGeometry g = test::small_cbct(48, 40, 2.0);
    for (DrrMode mode : {DrrMode::TumorFree, DrrMode::TumorOnly, DrrMode::Breathing}) {
        ASSERT_TRUE(placed.volume(mode).built());
        EXPECT_TRUE(placed.volume(mode).mu.grid.same_grid(direct.volume(mode).mu.grid, 1e-9));
        for (double angle : {0.0, 75.0}) {
            const ImageF a = render_drr_cpu(direct.volume(mode), ViewGeometry::make(g, angle), {});
            const ImageF b = render_drr_cpu(placed.volume(mode), ViewGeometry::make(g, angle), {});
            EXPECT_EQ(a.px, b.px) << "mode " << int(mode) << " angle " << angle;
        }
    }
    VolumeF other = hu;
    other.grid.spacing_mm *= 1.5;
    EXPECT_THROW(placed_scene(make_tracking_scene(p.hu, p.label, 0.02), other, label), std::logic_error);
}

TEST(Scene, TrackingSceneHoldsTheSameValuesInLessMemory) {
    const Phantom p = make_phantom();
    expect_lean_scene_matches(p.hu, p.label);
}

TEST(Scene, TrackingSceneOfATumourAtTheGridsCorner) {
    // The kept box is clipped by the grid: a label in a corner, against two faces.
    Phantom p = make_phantom();
    p.label = VolumeU8(p.hu.grid, 0);
    const auto& n = p.hu.grid.size;
    for (int k = n[2] - 3; k < n[2]; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 1; i < 4; ++i) {
                p.label.at(i, j, k) = 1;
                p.hu.at(i, j, k) = 40.0f;
            }
    expect_lean_scene_matches(p.hu, p.label);
}

}  // namespace
}  // namespace lt
