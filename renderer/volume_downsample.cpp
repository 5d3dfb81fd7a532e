#include "renderer/volume_downsample.h"

#include <algorithm>

#include "core/errors.h"
#include "core/parallel.h"

namespace lt {

VolumeF downsample_mean(const VolumeF& v, int fxy, int fz) {
    if (fxy < 1 || fz < 1) throw UsageError("downsample factor must be >= 1");
    GridGeometry g = v.grid;
    const auto& s = v.grid.size;
    g.size = {(s[0] + fxy - 1) / fxy, (s[1] + fxy - 1) / fxy, (s[2] + fz - 1) / fz};
    g.spacing_mm = v.grid.spacing_mm * glm::dvec3(fxy, fxy, fz);
    // The coarse voxel's centre is the mean of its fine voxel centres (full blocks).
    g.origin_mm = v.grid.index_to_world(glm::dvec3(0.5 * (fxy - 1), 0.5 * (fxy - 1), 0.5 * (fz - 1)));
    VolumeF out(g, 0.0f);
    parallel_for(g.size[2], [&](int kb, int ke) {
        for (int K = kb; K < ke; ++K)
            for (int J = 0; J < g.size[1]; ++J)
                for (int I = 0; I < g.size[0]; ++I) {
                    double sum = 0.0;
                    int n = 0;
                    for (int k = K * fz; k < std::min(s[2], K * fz + fz); ++k)
                        for (int j = J * fxy; j < std::min(s[1], J * fxy + fxy); ++j)
                            for (int i = I * fxy; i < std::min(s[0], I * fxy + fxy); ++i) {
                                sum += v.at(i, j, k);
                                ++n;
                            }
                    out.at(I, J, K) = float(sum / n);
                }
    }, 4);
    return out;
}

}  // namespace lt
