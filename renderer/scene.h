// The planning scene: CT, tumour label and the three attenuation volumes the
// tracker projects (full, tumour-free, tumour-only).
#pragma once
#include <array>

#include "renderer/drr_cpu.h"

namespace lt {

enum class DrrMode { Full, TumorFree, TumorOnly };

// Tumour voxels replaced by the mean HU of the surrounding lung (a shell around the label,
// voxels in the lung HU range), not by air. Throws UsageError when the label is empty.
VolumeF make_tumor_free_hu(const VolumeF& hu, const VolumeU8& label);
// HU only inside the label; everything else set to air (-1000 HU: mu 0).
VolumeF make_tumor_only_hu(const VolumeF& hu, const VolumeU8& label);

struct Scene {
    MuVolume full, tumor_free, tumor_only;
    std::array<int, 3> tumor_min{0, 0, 0}, tumor_max{-1, -1, -1};  // label bounding box (voxels)
    glm::dvec3 tumor_centroid_mm{0.0};

    const MuVolume& volume(DrrMode m) const {
        return m == DrrMode::Full ? full : m == DrrMode::TumorFree ? tumor_free : tumor_only;
    }
};

Scene make_scene(const VolumeF& hu, const VolumeU8& label, double mu_water_per_mm = 0.0193);

}  // namespace lt
