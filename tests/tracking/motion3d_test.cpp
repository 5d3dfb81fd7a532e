// The 3D motion estimate (tracking/motion3d.h) against analytic oracles: 3D positions drawn
// from a known Gaussian (or a known breathing path), projected exactly through the geometry
// with angles that decrease and wrap (90 -> -270) and a detector offset; what comes back is
// compared with the samples' own moments.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "tracking/motion3d.h"

namespace lt {
namespace {

constexpr double kPi = 3.14159265358979323846;

CbctGeometry scan(int n, double start_deg = 90.0, double arc_deg = -360.0, bool times = true) {
    CbctGeometry g;
    g.sad_mm = 1000.0;
    g.sid_mm = 1536.0;
    g.detector = DetectorSpec{512, 384, 0.8, 0.8};
    g.isocenter_mm = glm::dvec3(4.0, -12.0, 30.0);
    for (int i = 0; i < n; ++i) {
        ProjectionEntry p;
        p.file = "p.exr";
        p.angle_deg = start_deg + arc_deg * double(i) / double(n);
        p.time_s = times ? 0.18 * i : 0.0;
        p.offset_mm = glm::dvec2(15.0, -10.0);  // a shifted detector (half-fan style)
        g.projections.push_back(p);
    }
    return g;
}

struct Normal {
    std::mt19937_64 rng;
    explicit Normal(std::uint64_t seed) : rng(seed) {}
    double operator()() {  // Box–Muller: the same numbers on every standard library
        const double u1 = (double(rng() >> 11) + 0.5) / 9007199254740992.0;
        const double u2 = (double(rng() >> 11) + 0.5) / 9007199254740992.0;
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
    }
};

// Σ with SDs (1.5, 2.5, 4) mm (LR, AP, SI) and correlations AP–SI 0.8, LR–SI −0.4, LR–AP −0.2.
glm::dmat3 test_covariance() {
    const glm::dvec3 sd(1.5, 2.5, 4.0);
    const double c[3][3] = {{1, -0.2, -0.4}, {-0.2, 1, 0.8}, {-0.4, 0.8, 1}};
    glm::dmat3 m;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) m[a][b] = c[a][b] * sd[a] * sd[b];
    return m;
}

struct Sampled {
    std::vector<glm::dvec3> truth;
    std::vector<Motion3dObservation> obs;
};

// Positions mean + L z (L L^T = cov), each projected exactly, plus detector noise (px).
Sampled sample(const CbctGeometry& g, const glm::dvec3& mean, const glm::dmat3& cov, double noise_px,
               std::uint64_t seed) {
    // Cholesky of cov by hand (3x3).
    glm::dmat3 l(0.0);
    l[0][0] = std::sqrt(cov[0][0]);
    l[0][1] = cov[0][1] / l[0][0];
    l[0][2] = cov[0][2] / l[0][0];
    l[1][1] = std::sqrt(cov[1][1] - l[0][1] * l[0][1]);
    l[1][2] = (cov[1][2] - l[0][1] * l[0][2]) / l[1][1];
    l[2][2] = std::sqrt(cov[2][2] - l[0][2] * l[0][2] - l[1][2] * l[1][2]);
    Normal z(seed);
    Sampled s;
    for (std::size_t i = 0; i < g.projections.size(); ++i) {
        // Braces: their elements are evaluated in order, a constructor's arguments in an
        // unspecified one (gcc and clang differ), which gave each compiler other samples.
        const glm::dvec3 x = mean + l * glm::dvec3{z(), z(), z()};
        glm::dvec2 cr;
        if (!ViewGeometry::make(g, i).project(x, cr)) throw std::logic_error("behind the source");
        s.truth.push_back(x);
        s.obs.push_back({i, cr.x + noise_px * z(), cr.y + noise_px * z()});
    }
    return s;
}

void moments(const std::vector<glm::dvec3>& x, glm::dvec3& mean, glm::dvec3& sd, glm::dmat3& corr) {
    mean = glm::dvec3(0.0);
    for (const auto& p : x) mean += p;
    mean /= double(x.size());
    glm::dmat3 c(0.0);
    for (const auto& p : x) c += glm::outerProduct(p - mean, p - mean);
    c /= double(x.size());
    for (int a = 0; a < 3; ++a) sd[a] = std::sqrt(c[a][a]);
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) corr[a][b] = c[a][b] / (sd[a] * sd[b]);
}

bool all_finite(const Motion3dResult& r) {
    bool ok = true;
    for (int a = 0; a < 3; ++a) {
        ok = ok && std::isfinite(r.mean_mm[a]) && std::isfinite(r.sd_mm[a]) && std::isfinite(r.mean_uncertainty_mm[a]);
        ok = ok && std::isfinite(r.range_5_95_mm[a].x) && std::isfinite(r.range_5_95_mm[a].y);
        for (int b = 0; b < 3; ++b) ok = ok && std::isfinite(r.correlation[a][b]) && std::isfinite(r.covariance_mm2[a][b]);
    }
    for (const auto& p : r.trajectory)
        for (int a = 0; a < 3; ++a) ok = ok && std::isfinite(p.position_mm[a]) && std::isfinite(p.sd_mm[a]);
    return ok;
}

TEST(Motion3d, JacobianMatchesFiniteDifferencesOfProject) {
    const CbctGeometry g = scan(8);
    for (std::size_t i = 0; i < g.projections.size(); ++i) {
        const ViewGeometry v = ViewGeometry::make(g, i);
        const glm::dvec3 x = g.isocenter_mm + glm::dvec3(20.0, -35.0, 12.0);
        glm::dvec2 cr, ref;
        glm::dmat3x2 j;
        ASSERT_TRUE(project_with_jacobian(v, x, cr, j));
        ASSERT_TRUE(v.project(x, ref));
        EXPECT_TRUE(glm::length(cr - ref) < 1e-9) << i;
        for (int a = 0; a < 3; ++a) {
            glm::dvec3 d(0.0);
            d[a] = 1e-4;
            glm::dvec2 p, m;
            v.project(x + d, p);
            v.project(x - d, m);
            const glm::dvec2 num = (p - m) / 2e-4;
            EXPECT_TRUE(std::abs(num.x - j[a][0]) < 1e-6 && std::abs(num.y - j[a][1]) < 1e-6)
                << "projection " << i << " axis " << a << ": " << num.x << "," << num.y << " vs " << j[a][0] << "," << j[a][1];
        }
    }
}

TEST(Motion3d, MostProbablePointIsOnTheRayAndMaximisesTheDensity) {
    const glm::dmat3 cov = test_covariance();
    const glm::dmat3 inv = glm::inverse(cov);
    const glm::dvec3 mean(3.0, -1.0, 7.0);
    const Ray ray{glm::dvec3(900.0, -300.0, 40.0), glm::normalize(glm::dvec3(-0.9, 0.35, -0.04))};
    const glm::dvec3 x = most_probable_on_ray(ray, mean, cov);
    // On the ray: no component perpendicular to it.
    const glm::dvec3 rel = x - ray.origin_mm;
    EXPECT_TRUE(glm::length(rel - glm::dot(rel, ray.dir) * ray.dir) < 1e-9);
    // The Mahalanobis distance along the ray is smallest there (a brute-force scan in 1 µm steps).
    auto maha = [&](const glm::dvec3& p) { return glm::dot(p - mean, inv * (p - mean)); };
    const double t0 = glm::dot(rel, ray.dir);
    double best_t = 0.0, best = 1e300;
    for (double t = t0 - 30.0; t <= t0 + 30.0; t += 0.001)
        if (maha(ray.origin_mm + t * ray.dir) < best) best = maha(ray.origin_mm + t * ray.dir), best_t = t;
    EXPECT_TRUE(std::abs(best_t - t0) < 0.002) << best_t << " vs " << t0;
    // With an isotropic Σ it is the point of the ray nearest the mean.
    const glm::dvec3 xi = most_probable_on_ray(ray, mean, glm::dmat3(4.0));
    const glm::dvec3 nearest = ray.origin_mm + glm::dot(mean - ray.origin_mm, ray.dir) * ray.dir;
    EXPECT_TRUE(glm::length(xi - nearest) < 1e-9);
}

TEST(Motion3d, RayIntersectionOfExactRaysIsThePoint) {
    const CbctGeometry g = scan(12);
    const glm::dvec3 p = g.isocenter_mm + glm::dvec3(7.0, -5.0, 11.0);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < g.projections.size(); ++i) {
        const ViewGeometry v = ViewGeometry::make(g, i);
        glm::dvec2 cr;
        ASSERT_TRUE(v.project(p, cr));
        rays.push_back(v.ray_through(cr.x, cr.y));
    }
    glm::dvec3 x;
    ASSERT_TRUE(ray_intersection(rays, x));
    EXPECT_TRUE(glm::length(x - p) < 1e-6);
    EXPECT_FALSE(ray_intersection({rays[0], rays[0]}, x));
}

// The main oracle: 660 projections over 90 -> -270 deg with a detector offset, positions drawn
// from a correlated Gaussian away from the isocentre, 0.5 px of detector noise. The fit must
// find the samples' mean, SDs and correlations, and its positions must beat the baseline.
TEST(Motion3d, RecoversMeanSdAndCorrelationOfAGaussian) {
    const CbctGeometry g = scan(660);
    const glm::dvec3 true_mean = g.isocenter_mm + glm::dvec3(3.0, -2.0, 5.0);
    const Sampled s = sample(g, true_mean, test_covariance(), 0.5, 7);
    Motion3dOptions opt;
    opt.measurement_sd_mm = 0.5 * 0.8 * 1000.0 / 1536.0;  // the 0.5 px added
    const Motion3dResult r = estimate_motion3d(g, s.obs, g.isocenter_mm, opt);
    ASSERT_EQ(r.status, Motion3dStatus::Ok) << r.message;
    EXPECT_EQ(r.method, Motion3dMethod::Poulsen);
    EXPECT_EQ(r.frames_used, 660u);
    EXPECT_TRUE(r.time_ordered);
    ASSERT_TRUE(all_finite(r));
    glm::dvec3 m, sd;
    glm::dmat3 corr;
    moments(s.truth, m, sd, corr);
    for (int a = 0; a < 3; ++a) {
        // SE of a mean ~ SD/sqrt(N) <= 0.16 mm here; of an SD ~ SD/sqrt(2N) <= 0.11 mm.
        EXPECT_TRUE(std::abs(r.mean_mm[a] - m[a]) < 0.25) << "axis " << a << ": " << r.mean_mm[a] << " vs " << m[a];
        EXPECT_TRUE(std::abs(r.sd_mm[a] - sd[a]) < 0.25) << "axis " << a << ": " << r.sd_mm[a] << " vs " << sd[a];
        for (int b = 0; b < a; ++b)
            EXPECT_TRUE(std::abs(r.correlation[a][b] - corr[a][b]) < 0.08)
                << a << "," << b << ": " << r.correlation[a][b] << " vs " << corr[a][b];
        EXPECT_TRUE(r.mean_uncertainty_mm[a] > 0.01 && r.mean_uncertainty_mm[a] < 0.5) << r.mean_uncertainty_mm[a];
    }
    // Per-frame positions: the most probable point uses the correlations to place the depth;
    // the baseline puts every point at the isocentre's depth.
    Motion3dOptions base = opt;
    base.method = Motion3dMethod::IsoPlane;
    const Motion3dResult b = estimate_motion3d(g, s.obs, g.isocenter_mm, base);
    ASSERT_EQ(b.trajectory.size(), s.truth.size());
    double e_fit = 0.0, e_base = 0.0;
    for (std::size_t i = 0; i < s.truth.size(); ++i) {
        ASSERT_EQ(r.trajectory[i].projection, i);
        e_fit += glm::dot(r.trajectory[i].position_mm - s.truth[i], r.trajectory[i].position_mm - s.truth[i]);
        e_base += glm::dot(b.trajectory[i].position_mm - s.truth[i], b.trajectory[i].position_mm - s.truth[i]);
    }
    e_fit = std::sqrt(e_fit / 660.0);
    e_base = std::sqrt(e_base / 660.0);
    EXPECT_TRUE(e_fit < 0.8 * e_base) << e_fit << " vs baseline " << e_base;
    // The reported per-frame SDs describe the errors: RMS of error/SD per axis near 1.
    for (int a = 0; a < 3; ++a) {
        double z2 = 0.0;
        for (std::size_t i = 0; i < s.truth.size(); ++i) {
            const double z = (r.trajectory[i].position_mm[a] - s.truth[i][a]) / r.trajectory[i].sd_mm[a];
            z2 += z * z;
        }
        const double zr = std::sqrt(z2 / 660.0);
        EXPECT_TRUE(zr > 0.7 && zr < 1.4) << "axis " << a << ": rms(error/sd) " << zr;
    }
}

// A deterministic breathing path (SI and AP in phase, LR lagging), time ordered: the fit's
// mean and SD follow the path's own moments and the trajectory follows the path.
TEST(Motion3d, FollowsABreathingPathWithinAMillimetre) {
    const CbctGeometry g = scan(660);
    std::vector<Motion3dObservation> obs;
    std::vector<glm::dvec3> truth;
    for (std::size_t i = 0; i < g.projections.size(); ++i) {
        const double ph = 2.0 * kPi * g.projections[i].time_s / 4.0;
        const double b = std::pow(std::cos(0.5 * ph), 4);  // Lujan-like, exhale-dwelling
        const glm::dvec3 x = g.isocenter_mm + glm::dvec3(1.0 + 1.0 * std::sin(ph), 2.0 - 4.0 * b, -3.0 - 10.0 * b);
        glm::dvec2 cr;
        ASSERT_TRUE(ViewGeometry::make(g, i).project(x, cr));
        truth.push_back(x);
        obs.push_back({i, cr.x, cr.y});
    }
    Motion3dOptions exact;
    // Exact positions; AP and SI move as one (Σ of rank 2): a likelihood without any noise
    // would grow without bound as Σ flattens, so a small noise prior keeps it proper.
    exact.measurement_sd_mm = 0.05;
    const Motion3dResult r = estimate_motion3d(g, obs, g.isocenter_mm, exact);
    ASSERT_EQ(r.status, Motion3dStatus::Ok) << r.message;
    glm::dvec3 m, sd;
    glm::dmat3 corr;
    moments(truth, m, sd, corr);
    glm::dvec3 e2(0.0);
    for (std::size_t i = 0; i < truth.size(); ++i) e2 += (r.trajectory[i].position_mm - truth[i]) * (r.trajectory[i].position_mm - truth[i]);
    for (int a = 0; a < 3; ++a) {
        EXPECT_TRUE(std::abs(r.mean_mm[a] - m[a]) < 0.3) << "axis " << a << ": " << r.mean_mm[a] << " vs " << m[a];
        EXPECT_TRUE(std::abs(r.sd_mm[a] - sd[a]) < 0.3) << "axis " << a << ": " << r.sd_mm[a] << " vs " << sd[a];
        EXPECT_TRUE(std::sqrt(e2[a] / 660.0) < 1.0) << "axis " << a << " rms " << std::sqrt(e2[a] / 660.0);
    }
}

// The reported uncertainty of the mean is honest: over independent scans, the RMS of
// (error / uncertainty) stays near 1 (an overconfident or a useless figure fails).
TEST(Motion3d, MeanUncertaintyMatchesTheScatterOverScans) {
    const CbctGeometry g = scan(240);
    Motion3dOptions opt;
    opt.measurement_sd_mm = 0.5 * 0.8 * 1000.0 / 1536.0;  // the 0.5 px added
    double z2[3] = {0, 0, 0};
    const int scans = 12;
    for (int k = 0; k < scans; ++k) {
        const Sampled s = sample(g, g.isocenter_mm, test_covariance(), 0.5, 100 + std::uint64_t(k));
        const Motion3dResult r = estimate_motion3d(g, s.obs, g.isocenter_mm, opt);
        ASSERT_EQ(r.status, Motion3dStatus::Ok);
        for (int a = 0; a < 3; ++a) {
            const double z = (r.mean_mm[a] - g.isocenter_mm[a]) / r.mean_uncertainty_mm[a];
            z2[a] += z * z;
        }
    }
    for (int a = 0; a < 3; ++a) {
        const double zr = std::sqrt(z2[a] / scans);
        EXPECT_TRUE(zr > 0.4 && zr < 2.0) << "axis " << a << ": rms(error/uncertainty) " << zr;
    }
}

// A tracking failure that kept a trusted status (60 px off, 31 mm at the isocentre) leaves the
// fit and the trajectory; clean Gaussian frames lose none. 30 px was not gross: along v it is
// 3.9 SDs of the projected SI spread (4 mm), and a draw that sat 1-2 SDs the other way brought
// it under the 5.3-SD rejection (outlier_p 1e-6), as for 6 of 120 such frames over 60 seeds.
TEST(Motion3d, AGrossOutlierIsRejectedAndCleanFramesAreKept) {
    const CbctGeometry g = scan(660);
    Sampled s = sample(g, g.isocenter_mm, test_covariance(), 0.5, 11);
    Motion3dOptions opt;
    opt.measurement_sd_mm = 0.5 * 0.8 * 1000.0 / 1536.0;
    const Motion3dResult clean = estimate_motion3d(g, s.obs, g.isocenter_mm, opt);
    ASSERT_EQ(clean.status, Motion3dStatus::Ok);
    EXPECT_TRUE(clean.rejected.empty()) << clean.rejected.size();
    EXPECT_EQ(clean.frames_used, 660u);
    s.obs[300].u_px += 60.0;
    s.obs[301].v_px -= 60.0;
    const Motion3dResult r = estimate_motion3d(g, s.obs, g.isocenter_mm, opt);
    ASSERT_EQ(r.status, Motion3dStatus::Ok);
    ASSERT_EQ(r.rejected.size(), 2u);
    EXPECT_EQ(r.rejected[0], 300u);
    EXPECT_EQ(r.rejected[1], 301u);
    EXPECT_EQ(r.frames_used, 658u);
    ASSERT_EQ(r.trajectory.size(), 658u);
    EXPECT_EQ(r.trajectory[300].projection, 302u);
    EXPECT_FALSE(r.trajectory[300].continues);  // the rejected frames are a gap
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(std::abs(r.mean_mm[a] - clean.mean_mm[a]) < 0.02) << a;
    opt.outlier_p = 0.0;  // off: both stay
    EXPECT_EQ(estimate_motion3d(g, s.obs, g.isocenter_mm, opt).frames_used, 660u);
}

TEST(Motion3d, TooFewFramesSaysSoAndStaysFinite) {
    const CbctGeometry g = scan(660);
    const Sampled s = sample(g, g.isocenter_mm, test_covariance(), 0.5, 3);
    const std::vector<Motion3dObservation> five(s.obs.begin(), s.obs.begin() + 5);
    const Motion3dResult r = estimate_motion3d(g, five, g.isocenter_mm);
    EXPECT_EQ(r.status, Motion3dStatus::TooFewFrames);
    EXPECT_EQ(r.method, Motion3dMethod::IsoPlane);
    EXPECT_FALSE(r.message.empty());
    EXPECT_EQ(r.trajectory.size(), 5u);
    EXPECT_TRUE(all_finite(r));

    const Motion3dResult none = estimate_motion3d(g, {}, g.isocenter_mm);
    EXPECT_EQ(none.status, Motion3dStatus::TooFewFrames);
    EXPECT_EQ(none.frames_used, 0u);
    EXPECT_TRUE(none.trajectory.empty());
    EXPECT_TRUE(all_finite(none));
}

TEST(Motion3d, AllAtOneAngleIsANarrowArcNotAFit) {
    CbctGeometry g = scan(100);
    for (auto& p : g.projections) p.angle_deg = 30.0;
    const Sampled s = sample(g, g.isocenter_mm, test_covariance(), 0.5, 4);
    const Motion3dResult r = estimate_motion3d(g, s.obs, g.isocenter_mm);
    EXPECT_EQ(r.status, Motion3dStatus::NarrowArc) << to_string(r.status);
    EXPECT_EQ(r.method, Motion3dMethod::IsoPlane);
    EXPECT_EQ(r.trajectory.size(), 100u);
    EXPECT_TRUE(all_finite(r));
    // A 30-degree arc is enough.
    const CbctGeometry arc = scan(100, 90.0, -30.0);
    const Sampled sa = sample(arc, arc.isocenter_mm, test_covariance(), 0.5, 4);
    EXPECT_EQ(estimate_motion3d(arc, sa.obs, arc.isocenter_mm).status, Motion3dStatus::Ok);
}

TEST(Motion3d, StillTumourConvergesToZeroSdWithoutNaN) {
    const CbctGeometry g = scan(200);
    const Sampled s = sample(g, g.isocenter_mm + glm::dvec3(2.0, 1.0, -1.0), glm::dmat3(1e-12), 0.0, 5);
    const Motion3dResult r = estimate_motion3d(g, s.obs, g.isocenter_mm);
    ASSERT_EQ(r.status, Motion3dStatus::Ok) << r.message;
    EXPECT_TRUE(all_finite(r));
    for (int a = 0; a < 3; ++a) {
        EXPECT_TRUE(std::abs(r.mean_mm[a] - s.truth[0][a]) < 0.01) << a;
        EXPECT_TRUE(r.sd_mm[a] < 0.1) << a << ": " << r.sd_mm[a];
    }
}

TEST(Motion3d, WithoutTimesTheOrderIsTheAcquisitionsAndGapsBreakTheLine) {
    const CbctGeometry g = scan(120, 90.0, -360.0, false);
    Sampled s = sample(g, g.isocenter_mm, test_covariance(), 0.5, 6);
    s.obs.erase(s.obs.begin() + 50);                 // an excluded frame
    std::swap(s.obs[3], s.obs[70]);                  // given out of order
    const Motion3dResult r = estimate_motion3d(g, s.obs, g.isocenter_mm);
    ASSERT_EQ(r.status, Motion3dStatus::Ok);
    EXPECT_FALSE(r.time_ordered);
    ASSERT_EQ(r.trajectory.size(), 119u);
    for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
        EXPECT_LT(r.trajectory[i - 1].projection, r.trajectory[i].projection);
        EXPECT_EQ(r.trajectory[i].continues, r.trajectory[i].projection == r.trajectory[i - 1].projection + 1) << i;
    }
    EXPECT_FALSE(r.trajectory[0].continues);
    EXPECT_FALSE(r.trajectory[50].continues);  // projection 51 follows 49
}

TEST(Motion3d, SmootherStaysInsideRunsAndReducesNoise) {
    const CbctGeometry g = scan(660);
    std::vector<Motion3dObservation> obs;
    std::vector<glm::dvec3> truth;
    Normal z(9);
    for (std::size_t i = 0; i < g.projections.size(); ++i) {
        const double ph = 2.0 * kPi * g.projections[i].time_s / 4.0;
        const glm::dvec3 x = g.isocenter_mm + glm::dvec3(0.5 * std::sin(ph), 2.0 * std::cos(ph), 5.0 * std::cos(ph));
        glm::dvec2 cr;
        ASSERT_TRUE(ViewGeometry::make(g, i).project(x, cr));
        truth.push_back(x);
        obs.push_back({i, cr.x + 1.0 * z(), cr.y + 1.0 * z()});
    }
    Motion3dOptions opt;
    const Motion3dResult plain = estimate_motion3d(g, obs, g.isocenter_mm, opt);
    opt.method = Motion3dMethod::PoulsenSmoothed;
    const Motion3dResult smooth = estimate_motion3d(g, obs, g.isocenter_mm, opt);
    ASSERT_EQ(smooth.status, Motion3dStatus::Ok);
    EXPECT_EQ(smooth.method, Motion3dMethod::PoulsenSmoothed);
    double ep = 0.0, es = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        ep += glm::dot(plain.trajectory[i].position_mm - truth[i], plain.trajectory[i].position_mm - truth[i]);
        es += glm::dot(smooth.trajectory[i].position_mm - truth[i], smooth.trajectory[i].position_mm - truth[i]);
    }
    EXPECT_TRUE(es < 0.8 * ep) << std::sqrt(es / 660) << " vs " << std::sqrt(ep / 660);
    // A lone frame between two gaps is left as it is.
    std::vector<Motion3dObservation> gappy;
    for (const auto& o : obs)
        if (o.projection != 99 && o.projection != 101) gappy.push_back(o);
    const Motion3dResult a = estimate_motion3d(g, gappy, g.isocenter_mm, Motion3dOptions{});
    const Motion3dResult b = estimate_motion3d(g, gappy, g.isocenter_mm, opt);
    EXPECT_TRUE(glm::length(a.trajectory[99].position_mm - b.trajectory[99].position_mm) < 1e-9);
    EXPECT_EQ(a.trajectory[99].projection, 100u);
}

TEST(Motion3d, BadObservationsAreRefused) {
    const CbctGeometry g = scan(20);
    EXPECT_THROW(estimate_motion3d(g, {{20, 1.0, 1.0}}, g.isocenter_mm), std::invalid_argument);
    EXPECT_THROW(estimate_motion3d(g, {{1, NAN, 1.0}}, g.isocenter_mm), std::invalid_argument);
    EXPECT_THROW(estimate_motion3d(g, {{1, 1.0, 1.0}, {1, 2.0, 2.0}}, g.isocenter_mm), std::invalid_argument);
    EXPECT_THROW(parse_motion3d_method("kalman"), std::exception);
    EXPECT_EQ(parse_motion3d_method("poulsen"), Motion3dMethod::Poulsen);
}

}  // namespace
}  // namespace lt
