#include "sim/planning_scan.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/parallel.h"
#include "sim/rng.h"

namespace lt::sim {

double planning_ct_hu(double hu, const PlanningScanParams& p) {
    const double soft = p.soft_gain * std::min(hu, p.bone_threshold_hu);
    const double bone = hu > p.bone_threshold_hu ? p.bone_gain * (hu - p.bone_threshold_hu) : 0.0;
    return std::max(-1000.0, soft + bone);
}

std::vector<double> gaussian_taps(double sigma) {
    if (!(sigma > 0.0)) return {1.0};
    const int rad = std::max(1, int(std::ceil(3.0 * sigma)));
    std::vector<double> k(2 * rad + 1);
    double sum = 0.0;
    for (int i = -rad; i <= rad; ++i) sum += k[i + rad] = std::exp(-0.5 * i * i / (sigma * sigma));
    for (auto& v : k) v /= sum;
    return k;
}

void blur_volume(VolumeF& v, double sigma_mm) {
    const auto n = v.grid.size;
    for (int axis = 0; axis < 3; ++axis) {
        const std::vector<double> k = gaussian_taps(sigma_mm / v.grid.spacing_mm[axis]);
        if (k.size() == 1) continue;
        const int rad = int(k.size() / 2);
        const std::size_t stride = axis == 0 ? 1 : (axis == 1 ? std::size_t(n[0]) : std::size_t(n[0]) * n[1]);
        const int len = n[axis];
        // Lines along `axis`: (i, j, k) with the axis coordinate zero; parallel over the outer one.
        const int outer = axis == 2 ? n[1] : n[2];
        parallel_for(outer, [&](int b, int e) {
            std::vector<float> line(static_cast<std::size_t>(len));
            for (int o = b; o < e; ++o) {
                const int inner = axis == 0 ? n[1] : n[0];
                for (int q = 0; q < inner; ++q) {
                    std::size_t base;
                    if (axis == 0) base = v.index(0, q, o);
                    else if (axis == 1) base = v.index(q, 0, o);
                    else base = v.index(q, o, 0);
                    for (int t = 0; t < len; ++t) line[std::size_t(t)] = v.voxels[base + std::size_t(t) * stride];
                    for (int t = 0; t < len; ++t) {
                        double s = 0.0;
                        for (int d = -rad; d <= rad; ++d) s += k[std::size_t(d + rad)] * line[std::size_t(std::clamp(t + d, 0, len - 1))];
                        v.voxels[base + std::size_t(t) * stride] = float(s);
                    }
                }
            }
        });
    }
}

VolumeF planning_ct(const VolumeF& true_hu, const PlanningScanParams& p, std::uint64_t seed) {
    // White noise of sigma w becomes w·sqrt(Σ taps²) per axis after the separable kernel.
    double gain = 1.0;
    for (int a = 0; a < 3; ++a) {
        double s2 = 0.0;
        for (double t : gaussian_taps(p.kernel_sigma_mm / true_hu.grid.spacing_mm[a])) s2 += t * t;
        gain *= std::sqrt(s2);
    }
    const double white = p.noise_hu / gain;
    const std::uint64_t noise_seed = hash_combine(seed, 0xC7u);
    VolumeF ct(true_hu.grid);
    parallel_for(true_hu.grid.size[2], [&](int kb, int ke) {
        for (std::size_t q = std::size_t(kb) * true_hu.grid.size[0] * true_hu.grid.size[1];
             q < std::size_t(ke) * true_hu.grid.size[0] * true_hu.grid.size[1]; ++q) {
            const double hu = true_hu.voxels[q];
            double v = planning_ct_hu(hu, p);
            if (hu > -999.0) {
                v += hashed_unit_noise(hash_combine(noise_seed, q)) * white;
            }
            ct.voxels[q] = float(v);
        }
    });
    blur_volume(ct, p.kernel_sigma_mm);
    for (auto& v : ct.voxels) v = std::round(v);
    return ct;
}

}  // namespace lt::sim
