// HU -> linear attenuation: mu = mu_water · max(0, 1 + HU/1000)  (1/mm).
#pragma once
#include "core/volume.h"

namespace lt {

inline constexpr double kMuWaterPerMm = 0.0193;

inline float hu_to_mu(float hu, double mu_water_per_mm = kMuWaterPerMm) {
    const double m = mu_water_per_mm * (1.0 + double(hu) / 1000.0);
    return m > 0.0 ? float(m) : 0.0f;
}

VolumeF hu_volume_to_mu(const VolumeF& hu, double mu_water_per_mm = kMuWaterPerMm);

}  // namespace lt
