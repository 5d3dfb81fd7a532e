#include "renderer/attenuation.h"

#include "core/parallel.h"

namespace lt {

VolumeF hu_volume_to_mu(const VolumeF& hu, double mu_water_per_mm) {
    VolumeF mu;
    mu.grid = hu.grid;
    mu.voxels.resize(hu.voxels.size());
    const int n = int((hu.voxels.size() + 4095) / 4096);  // blocks of 4096 voxels
    parallel_for(n, [&](int b, int e) {
        const std::size_t end = std::min(hu.voxels.size(), std::size_t(e) * 4096);
        for (std::size_t v = std::size_t(b) * 4096; v < end; ++v) mu.voxels[v] = hu_to_mu(hu.voxels[v], mu_water_per_mm);
    });
    return mu;
}

}  // namespace lt
