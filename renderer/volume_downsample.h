// A coarse copy of a volume: the block mean (the simulator's static projector and the setup
// registration both project one).
#pragma once
#include "core/volume.h"

namespace lt {

// Mean over factor^3 blocks (the last block may be partial): a band-limited coarse copy.
// factor_z may differ (thin slices are kept when factor_z == 1). UsageError for a factor < 1.
VolumeF downsample_mean(const VolumeF& v, int factor_xy, int factor_z);

}  // namespace lt
