// Small phantoms and views for the GL tests (llvmpipe is slow: 64^3 volumes, 128^2 detectors).
#pragma once
#include <cmath>

#include "core/geometry.h"
#include "renderer/drr_cpu.h"

namespace lt::test {

// Body ellipsoid of soft tissue with a denser "bone" bar and a sphere "tumour"; 64^3 at 2 mm,
// centred on the isocentre. Edges are sharp (voxel data), as in a CT.
inline MuVolume phantom_volume(int n = 64, double spacing_mm = 2.0) {
    GridGeometry g;
    g.size = {n, n, n};
    g.spacing_mm = glm::dvec3(spacing_mm);
    g.origin_mm = -0.5 * (n - 1) * g.spacing_mm;
    VolumeF mu(g, 0.0f);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const glm::dvec3 p = g.index_to_world(glm::dvec3(i, j, k));
                float v = 0.0f;
                const double e = (p.x / 52) * (p.x / 52) + (p.y / 40) * (p.y / 40) + (p.z / 56) * (p.z / 56);
                if (e <= 1.0) v = 0.019f;
                if (std::abs(p.x - 10) < 6 && std::abs(p.y + 15) < 8 && std::abs(p.z) < 40) v = 0.035f;
                const glm::dvec3 t = p - glm::dvec3(-18, 6, 10);
                if (glm::dot(t, t) < 12.0 * 12.0) v = 0.024f;
                mu.at(i, j, k) = v;
            }
    return make_mu_volume(std::move(mu));
}

inline CbctGeometry small_geometry(int cols = 128, int rows = 128) {
    CbctGeometry g;
    g.sad_mm = 1000.0;
    g.sid_mm = 1536.0;
    g.detector.cols = cols;
    g.detector.rows = rows;
    g.detector.pixel_u_mm = g.detector.pixel_v_mm = 1.6;
    return g;
}

struct RelErr {
    double rel_rms = 0.0, max_abs = 0.0, ref_rms = 0.0;
};
// Relative RMS of a vs reference b (RMS of the difference over RMS of b), NaN-propagating.
template <class A, class B>
RelErr compare(const A& a, const B& b) {
    double d2 = 0.0, b2 = 0.0, mx = 0.0;
    for (std::size_t i = 0; i < b.px.size(); ++i) {
        const double d = double(a.px[i]) - double(b.px[i]);
        d2 += d * d;
        b2 += double(b.px[i]) * double(b.px[i]);
        if (!(std::abs(d) <= mx)) mx = std::abs(d);
    }
    const double n = double(b.px.size());
    return RelErr{std::sqrt(d2 / n) / std::sqrt(b2 / n), mx, std::sqrt(b2 / n)};
}

}  // namespace lt::test
