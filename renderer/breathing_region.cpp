#include "renderer/breathing_region.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/huge_pages.h"
#include "core/parallel.h"

namespace lt {
namespace {

// Per slice, the thin voxels that a 4-connected path of thin voxels joins to the slice's border:
// the air around the body (marked 2 in `m`, where thin voxels are 1).
void mark_outside_air(std::uint8_t* m, int nx, int ny) {
    std::vector<int> stack;
    const auto push = [&](int x, int y) {
        std::uint8_t& v = m[std::size_t(y) * nx + x];
        if (v == 1) {
            v = 2;
            stack.push_back(y * nx + x);
        }
    };
    for (int x = 0; x < nx; ++x) push(x, 0), push(x, ny - 1);
    for (int y = 0; y < ny; ++y) push(0, y), push(nx - 1, y);
    while (!stack.empty()) {
        const int p = stack.back();
        stack.pop_back();
        const int x = p % nx, y = p / nx;
        if (x > 0) push(x - 1, y);
        if (x + 1 < nx) push(x + 1, y);
        if (y > 0) push(x, y - 1);
        if (y + 1 < ny) push(x, y + 1);
    }
}

// The set (1) grown by r voxels along one axis: a box of side 2r + 1. Along x a running distance
// per row; along y and z whole rows (slices) OR-ed together, which stays in cache.
void dilate_axis(std::vector<std::uint8_t>& m, const std::array<int, 3>& n, int axis, int r) {
    if (r <= 0) return;
    const std::size_t nx = std::size_t(n[0]), slice = nx * std::size_t(n[1]);
    if (axis == 0) {
        parallel_for(n[1] * n[2], [&](int b, int e) {
            std::vector<std::uint8_t> row(nx);
            for (int l = b; l < e; ++l) {
                std::uint8_t* p = m.data() + std::size_t(l) * nx;
                std::copy(p, p + nx, row.begin());
                int last = -(1 << 20);
                for (int i = 0; i < n[0]; ++i) {
                    if (row[std::size_t(i)]) last = i;
                    if (i - last <= r) p[i] = 1;
                }
                last = 1 << 20;
                for (int i = n[0] - 1; i >= 0; --i) {
                    if (row[std::size_t(i)]) last = i;
                    if (last - i <= r) p[i] = 1;
                }
            }
        });
        return;
    }
    // Rows of `len` bytes, `count` of them along the axis: y within each slice (slices in
    // parallel), z over whole slices (output slices in parallel).
    const auto or_rows = [&](std::uint8_t* base, const std::uint8_t* in, std::size_t len, int count, int j) {
        std::uint8_t* __restrict out = base + std::size_t(j) * len;
        for (int k = std::max(0, j - r); k <= std::min(count - 1, j + r); ++k) {
            const std::uint8_t* __restrict src = in + std::size_t(k) * len;  // a copy: never `out`
            for (std::size_t i = 0; i < len; ++i) out[i] |= src[i];
        }
    };
    if (axis == 1) {
        parallel_for(n[2], [&](int k0, int k1) {
            std::vector<std::uint8_t> in(slice);
            for (int k = k0; k < k1; ++k) {
                std::uint8_t* base = m.data() + std::size_t(k) * slice;
                std::copy(base, base + slice, in.begin());
                for (int j = 0; j < n[1]; ++j) or_rows(base, in.data(), nx, n[1], j);
            }
        }, 1);
        return;
    }
    const std::vector<std::uint8_t> in(m);
    parallel_for(n[2], [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j) or_rows(m.data(), in.data(), slice, n[2], j);
    }, 1);
}

void grow(std::vector<std::uint8_t>& m, const std::array<int, 3>& n, const glm::dvec3& spacing_mm, double mm) {
    for (int a = 0; a < 3; ++a) {
        const double sp = std::abs(spacing_mm[a]);
        dilate_axis(m, n, a, sp > 0.0 ? int(std::lround(mm / sp)) : 0);
    }
}

void invert(std::vector<std::uint8_t>& m) {
    for (std::uint8_t& v : m) v = v ? 0 : 1;
}

}  // namespace

std::vector<std::uint8_t> breathing_region(const VolumeF& mu, double mu_water_per_mm, const BreathingRegionOptions& opts) {
    const std::array<int, 3> n = mu.grid.size;
    // On a grid of about coarse_mm voxels (block means): the region's edge needs no finer, and a
    // clinical CT's 52 M voxels would make its morphology the set-up's slowest step.
    std::array<int, 3> f, cn;
    glm::dvec3 csp;
    for (int a = 0; a < 3; ++a) {
        const double sp = std::abs(mu.grid.spacing_mm[a]);
        f[a] = std::max(1, sp > 0.0 ? int(std::lround(opts.coarse_mm / sp)) : 1);
        cn[a] = (n[a] + f[a] - 1) / f[a];
        csp[a] = sp * f[a];
    }
    const float thin = float(mu_water_per_mm * (1.0 + opts.lung_below_hu / 1000.0));
    const std::size_t cslice = std::size_t(cn[0]) * std::size_t(cn[1]);
    std::vector<std::uint8_t> c(cslice * std::size_t(cn[2]), 0);
    parallel_for(cn[2], [&](int k0, int k1) {
        std::vector<double> sum(cslice);
        std::vector<int> cnt(cslice);
        for (int ck = k0; ck < k1; ++ck) {
            std::fill(sum.begin(), sum.end(), 0.0);
            std::fill(cnt.begin(), cnt.end(), 0);
            for (int k = ck * f[2]; k < std::min(n[2], (ck + 1) * f[2]); ++k)
                for (int j = 0; j < n[1]; ++j) {
                    const float* row = mu.voxels.data() + (std::size_t(k) * std::size_t(n[1]) + std::size_t(j)) * std::size_t(n[0]);
                    const std::size_t crow = std::size_t(j / f[1]) * std::size_t(cn[0]);
                    for (int ci = 0; ci < cn[0]; ++ci) {
                        const int i0 = ci * f[0], i1 = std::min(n[0], i0 + f[0]);
                        float acc = 0.0f;
                        for (int i = i0; i < i1; ++i) acc += std::isfinite(row[i]) ? row[i] : float(mu_water_per_mm);  // NaN: not thin
                        sum[crow + std::size_t(ci)] += acc;
                        cnt[crow + std::size_t(ci)] += i1 - i0;
                    }
                }
            std::uint8_t* s = c.data() + std::size_t(ck) * cslice;
            for (std::size_t i = 0; i < cslice; ++i) s[i] = cnt[i] && sum[i] < double(thin) * cnt[i] ? 1 : 0;
            mark_outside_air(s, cn[0], cn[1]);
            for (std::size_t i = 0; i < cslice; ++i) s[i] = s[i] == 1;  // the lungs
        }
    }, 1);
    // Closing (grown, then the complement grown by as much), then the margin.
    grow(c, cn, csp, opts.closing_mm);
    invert(c);
    grow(c, cn, csp, opts.closing_mm);
    invert(c);
    grow(c, cn, csp, opts.margin_mm);
    std::vector<std::uint8_t> m = huge_vector(mu.voxels.size(), std::uint8_t(0));
    parallel_for(n[2], [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < n[1]; ++j) {
                std::uint8_t* out = m.data() + (std::size_t(k) * std::size_t(n[1]) + std::size_t(j)) * std::size_t(n[0]);
                const std::uint8_t* in = c.data() + (std::size_t(k / f[2]) * std::size_t(cn[1]) + std::size_t(j / f[1])) * std::size_t(cn[0]);
                for (int ci = 0; ci < cn[0]; ++ci) {
                    const int i0 = ci * f[0], i1 = std::min(n[0], i0 + f[0]);
                    std::fill(out + i0, out + i1, in[ci]);
                }
            }
    });
    return m;
}

}  // namespace lt
