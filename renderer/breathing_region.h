// Where the anatomy breathes (issue #12): the lungs as the planning CT shows them (air-like voxels
// inside the body: the air around the patient is what reaches a slice's border) grown by a
// margin, so the vessels, the fissures, the hilum and the diaphragm's dome beside them are in.
// Outside it (the chest wall, the back, the arms, the couch) the anatomy stays still: lung slides
// against the pleura. The breathing reference moves only what lies inside (renderer/scene.h's
// static volume keeps the rest whole).
#pragma once
#include <cstdint>
#include <vector>

#include "core/volume.h"

namespace lt {

struct BreathingRegionOptions {
    double lung_below_hu = -400.0;  // a voxel this thin is lung (or air)
    double closing_mm = 10.0;       // vessels and fissures inside the lungs up to twice this across are lung
    double margin_mm = 3.0;         // then the lungs grown by this (a box in voxels, per axis)
    double coarse_mm = 2.0;         // worked out on voxels of about this side (block means), then
                                    // brought back to the CT's grid
};

// One byte per voxel of `mu` (attenuation per mm, mu_water_per_mm for water): 1 inside the region.
std::vector<std::uint8_t> breathing_region(const VolumeF& mu, double mu_water_per_mm,
                                           const BreathingRegionOptions& opts = {});

}  // namespace lt
