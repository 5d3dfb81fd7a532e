// Helpers for the DRR tests: grids, supersampled voxelisation and closed-form chords.
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

#include "core/geometry.h"
#include "core/volume.h"
#include "renderer/drr_cpu.h"

namespace lt::test {

// A grid of `size` voxels centred on `centre_mm`, identity direction.
inline GridGeometry centred_grid(std::array<int, 3> size, glm::dvec3 spacing_mm, glm::dvec3 centre_mm = glm::dvec3(0.0)) {
    GridGeometry g;
    g.size = size;
    g.spacing_mm = spacing_mm;
    g.origin_mm = centre_mm - 0.5 * glm::dvec3(size[0] - 1, size[1] - 1, size[2] - 1) * spacing_mm;
    return g;
}

// A small cone-beam geometry whose detector sees the whole test volume.
inline CbctGeometry small_cbct(int cols = 48, int rows = 40, double pixel_mm = 2.0, glm::dvec3 iso = glm::dvec3(0.0)) {
    CbctGeometry g;
    g.sad_mm = 1000.0;
    g.sid_mm = 1536.0;
    g.detector = DetectorSpec{cols, rows, pixel_mm, pixel_mm};
    g.isocenter_mm = iso;
    return g;
}

// Length of the segment a->b inside the axis-aligned box [lo, hi] (world), in double.
inline double chord_in_box(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& lo, const glm::dvec3& hi) {
    const glm::dvec3 d = b - a;
    double t0 = 0.0, t1 = 1.0;
    for (int ax = 0; ax < 3; ++ax) {
        if (d[ax] == 0.0) {
            if (a[ax] < lo[ax] || a[ax] > hi[ax]) return 0.0;
            continue;
        }
        double ta = (lo[ax] - a[ax]) / d[ax], tb = (hi[ax] - a[ax]) / d[ax];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t1 > t0 ? (t1 - t0) * glm::length(d) : 0.0;
}

// Length of the segment a->b inside the ellipsoid with semi-axes r along x, y, z around c.
inline double chord_in_ellipsoid(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& r) {
    const glm::dvec3 p = (a - c) / r, q = (b - a) / r;  // unit sphere frame, t in [0, 1]
    const double A = glm::dot(q, q), B = 2.0 * glm::dot(p, q), C = glm::dot(p, p) - 1.0;
    const double disc = B * B - 4.0 * A * C;
    if (!(disc > 0.0)) return 0.0;
    const double s = std::sqrt(disc);
    const double t0 = std::max(0.0, (-B - s) / (2.0 * A)), t1 = std::min(1.0, (-B + s) / (2.0 * A));
    return t1 > t0 ? (t1 - t0) * glm::length(b - a) : 0.0;
}

// mu × (fraction of each voxel inside `inside`), the fraction from n^3 sub-samples; voxels
// whose centre is farther than `margin_mm` from the surface (by `signed_dist`) are not
// sub-sampled: fully in or out.
inline VolumeF voxelise(const GridGeometry& g, float mu, const std::function<double(const glm::dvec3&)>& signed_dist,
                        int n = 8) {
    VolumeF v(g, 0.0f);
    const double margin = 0.5 * glm::length(g.spacing_mm) + 1e-9;
    for (int k = 0; k < g.size[2]; ++k)
        for (int j = 0; j < g.size[1]; ++j)
            for (int i = 0; i < g.size[0]; ++i) {
                const double sd = signed_dist(g.index_to_world(glm::dvec3(i, j, k)));
                if (sd < -margin) {
                    v.at(i, j, k) = mu;
                    continue;
                }
                if (sd > margin) continue;
                int in = 0;
                for (int c = 0; c < n; ++c)
                    for (int b = 0; b < n; ++b)
                        for (int a = 0; a < n; ++a) {
                            const glm::dvec3 sub(i - 0.5 + (a + 0.5) / n, j - 0.5 + (b + 0.5) / n, k - 0.5 + (c + 0.5) / n);
                            if (signed_dist(g.index_to_world(sub)) < 0.0) ++in;
                        }
                v.at(i, j, k) = float(mu * double(in) / double(n * n * n));
            }
    return v;
}

}  // namespace lt::test
