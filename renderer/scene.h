// The planning scene: CT, tumour label and the three attenuation volumes the
// tracker projects (full, tumour-free, tumour-only).
#pragma once
#include <cstdint>
#include <vector>
#include <array>

#include "renderer/drr.h"

namespace lt {

// Breathing: the part of the tumour-free volume that breathes (the lungs with their vessels, less
// their bone: renderer/breathing_region.h); tracking/breathing_reference.h moves it with the
// breathing and keeps the rest (bone, chest wall, mediastinum, back) still.
enum class DrrMode { Full, TumorFree, TumorOnly, Breathing };

// Tumour voxels replaced by the mean HU of the surrounding lung, not by air: the mean of
// the voxels within 5 mm of the label (outside it) whose HU is lung, -950..-400; -800 HU
// when that shell holds no lung. Throws UsageError when the label is empty or off-grid.
VolumeF make_tumor_free_hu(const VolumeF& hu, const VolumeU8& label);
// The fill value make_tumor_free_hu uses (HU).
float tumor_fill_hu(const VolumeF& hu, const VolumeU8& label);
// HU only inside the label; everything else set to air (-1000 HU: mu 0).
VolumeF make_tumor_only_hu(const VolumeF& hu, const VolumeU8& label);

struct Scene {
    MuVolume full, tumor_free, tumor_only;
    MuVolume breathing;  // the part of tumor_free that breathes (DrrMode::Breathing, make_breathing_volume);
                         // not built: none was made
    std::array<int, 3> tumor_min{0, 0, 0}, tumor_max{-1, -1, -1};  // label bounding box (voxels)
    glm::dvec3 tumor_centroid_mm{0.0};

    const MuVolume& volume(DrrMode m) const {
        return m == DrrMode::Full ? full : m == DrrMode::TumorFree ? tumor_free : m == DrrMode::TumorOnly ? tumor_only : breathing;
    }
};

// What counts as static anatomy (HU): bone, not the soft tissue, lung and blood that breathe.
constexpr double kStaticAnatomyHu = 150.0;
// The part of tumor_free that breathes: tumor_free less its bone, the bone being, at voxels of at
// least `min_hu`, their excess over their surroundings (there the non-bone mu grown into the bone
// from its surface, water deeper in, is what breathes: a rib in lung leaves lung, no hole); where
// `region` (one byte per voxel, renderer/breathing_region.h) is given and 0, nothing (the chest
// wall, the mediastinum, the back do not breathe with the lung). The rest of tumor_free is still.
MuVolume make_breathing_volume(const MuVolume& tumor_free, double mu_water_per_mm = 0.0193,
                               double min_hu = kStaticAnatomyHu, const std::vector<std::uint8_t>* region = nullptr);
// The breathing region of tumor_free for make_breathing_volume (renderer/breathing_region.h), or empty
// when the lungs cannot be told from the air around the patient (most of the label's voxels
// outside it: a CT cropped through the lungs), where everything but the bone breathes as before.
std::vector<std::uint8_t> breathing_region_of(const MuVolume& tumor_free, const VolumeU8& label, double mu_water_per_mm);

// The label's bounding box (voxels), its centroid (mean voxel centre, mm) and the three
// mu volumes. UsageError when the label is empty or not on the CT's grid.
// with_breathing: also the breathing volume (DrrMode::Breathing), which only the breathing reference reads.
Scene make_scene(const VolumeF& hu, const VolumeU8& label, double mu_water_per_mm = 0.0193, bool with_breathing = true);
// The scene the tracker needs (issue #15), the same values in a fraction of the memory and
// time: no full-CT volume (its grid only: the tracker never projects it; rendering it is a
// logic_error), the tumour-free volume in one pass, the tumour-only one kept over its box.
Scene make_tracking_scene(const VolumeF& hu, const VolumeU8& label, double mu_water_per_mm = 0.0193, bool with_breathing = true);

// The scene of a CT that was only re-placed (a setup pose: the same voxels on a moved grid,
// tracking/pose_registration.h apply_setup_pose): its volumes kept, their grid and the tumour's
// centroid those of `hu` and `label`. A logic_error when the grid's voxels differ in size or spacing.
Scene placed_scene(Scene s, const VolumeF& hu, const VolumeU8& label);

}  // namespace lt
