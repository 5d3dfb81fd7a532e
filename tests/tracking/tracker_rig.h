// The tracker's test rig on the analytic 2D scene (FakeBackend): projections of the anatomy
// and the tumour moved by known shifts, and the error of a result against them.
#pragma once
#include <cmath>
#include <random>

#include "fake_backend.h"
#include "tracking/tracker.h"

namespace lt::test {

constexpr double kTumorRadiusPx = 10.0, kTumorAmp = 0.6;

struct Frame {
    glm::dvec2 anatomy_shift, tumor_shift;  // detector pixels (tumour shift is on top of the anatomy's)
};

// Projection = anatomy moved by a + tumour (at c0 planning position) moved by a + t, + noise.
inline ImageF make_projection(const CbctGeometry& g, glm::dvec2 c0, const Frame& f, double noise_sigma, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, noise_sigma);
    ImageF img(g.detector.cols, g.detector.rows);
    for (int r = 0; r < img.height; ++r)
        for (int c = 0; c < img.width; ++c) {
            const double ac = c - f.anatomy_shift.x, ar = r - f.anatomy_shift.y;
            img.at(c, r) = float(anatomy(ac, ar) +
                                 bump(ac - f.tumor_shift.x, ar - f.tumor_shift.y, c0.x, c0.y, kTumorRadiusPx, kTumorAmp) +
                                 (noise_sigma > 0 ? noise(rng) : 0.0));
        }
    return img;
}

struct Rig {
    CbctGeometry g;
    Scene scene;
    glm::dvec2 c0;  // planning centroid on the detector (same for every angle used)
    test::FakeBackend backend;
    Rig(CbctGeometry geom, glm::dvec3 centre_mm, double amp = kTumorAmp)
        : g(std::move(geom)), scene(test::box_scene(centre_mm, 6)), c0(project(g, scene)),
          backend(g, anatomy, [c = c0, amp](double x, double y) { return bump(x, y, c.x, c.y, kTumorRadiusPx, amp); }) {}
    static glm::dvec2 project(const CbctGeometry& g, const Scene& s) {
        glm::dvec2 cr;
        ViewGeometry::make(g, std::size_t(0)).project(s.tumor_centroid_mm, cr);
        return cr;
    }
};

inline double error_px(const TrackResult& r, glm::dvec2 c0, const Frame& f) {
    return glm::length(glm::dvec2(r.u_px, r.v_px) - (c0 + f.anatomy_shift + f.tumor_shift));
}

}  // namespace lt::test
