#include "tracking/motion3d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "core/errors.h"

namespace lt {
namespace {

constexpr int kParams = 9;  // mean (3) + Cholesky factor of Σ (6, log diagonal)
using Vec = std::array<double, kParams>;
using Mat = std::array<double, kParams * kParams>;  // row-major

// In-place Cholesky of the n×n row-major a (lower factor); false when not positive definite.
bool cholesky(double* a, int n) {
    for (int j = 0; j < n; ++j) {
        double d = a[j * n + j];
        for (int k = 0; k < j; ++k) d -= a[j * n + k] * a[j * n + k];
        if (!(d > 0.0)) return false;
        d = std::sqrt(d);
        a[j * n + j] = d;
        for (int i = j + 1; i < n; ++i) {
            double s = a[i * n + j];
            for (int k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = s / d;
        }
    }
    return true;
}

// Solves L Lᵀ x = b with the factor from cholesky().
void cholesky_solve(const double* l, int n, double* b) {
    for (int i = 0; i < n; ++i) {
        double s = b[i];
        for (int k = 0; k < i; ++k) s -= l[i * n + k] * b[k];
        b[i] = s / l[i * n + i];
    }
    for (int i = n - 1; i >= 0; --i) {
        double s = b[i];
        for (int k = i + 1; k < n; ++k) s -= l[k * n + i] * b[k];
        b[i] = s / l[i * n + i];
    }
}

// Σ = L Lᵀ from the parameters (diagonal of L as logs: Σ stays positive definite).
glm::dmat3 covariance_from(const Vec& p) {
    glm::dmat3 l(0.0);  // glm: l[col][row]
    l[0][0] = std::exp(p[3]);
    l[0][1] = p[4];
    l[1][1] = std::exp(p[5]);
    l[0][2] = p[6];
    l[1][2] = p[7];
    l[2][2] = std::exp(p[8]);
    return l * glm::transpose(l);
}

// Parameters of a positive definite Σ (false when it is not).
bool params_from(const glm::dvec3& mean, const glm::dmat3& cov, Vec& p) {
    double a[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a[r * 3 + c] = cov[c][r];
    if (!cholesky(a, 3)) return false;
    p = {mean.x, mean.y, mean.z, std::log(a[0]), a[3], std::log(a[4]), a[6], a[7], std::log(a[8])};
    return true;
}

struct Frame {
    ViewGeometry view;
    glm::dvec2 cr{0.0};
    Ray ray;
};

// Negative log-likelihood per frame (constant dropped) of the projected Gaussian:
// S = J Σ Jᵀ + r² I, J the projection's Jacobian at the mean; +inf when undefined.
void frame_terms(const std::vector<Frame>& frames, const Vec& p, glm::dvec2 noise_var_px2, std::vector<double>& out) {
    const glm::dvec3 mean(p[0], p[1], p[2]);
    const glm::dmat3 cov = covariance_from(p);
    out.resize(frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
        glm::dvec2 cr;
        glm::dmat3x2 j;
        if (!project_with_jacobian(frames[i].view, mean, cr, j)) {
            out[i] = std::numeric_limits<double>::infinity();
            continue;
        }
        glm::dmat2 s = j * cov * glm::transpose(j);
        s[0][0] += noise_var_px2.x;
        s[1][1] += noise_var_px2.y;
        const double det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        if (!(det > 0.0)) {
            out[i] = std::numeric_limits<double>::infinity();
            continue;
        }
        const glm::dvec2 r = frames[i].cr - cr;
        const double q = (s[1][1] * r.x * r.x - 2.0 * s[0][1] * r.x * r.y + s[0][0] * r.y * r.y) / det;
        out[i] = 0.5 * (q + std::log(det));
    }
}

double total(const std::vector<Frame>& frames, const Vec& p, glm::dvec2 noise_var_px2, std::vector<double>& scratch) {
    frame_terms(frames, p, noise_var_px2, scratch);
    double s = 0.0;
    for (double t : scratch) s += t;
    return std::isfinite(s) ? s : std::numeric_limits<double>::infinity();
}

// Step per parameter for central differences: mm for the mean, log units for the diagonal.
constexpr double kStep = 1e-4;

void gradient_hessian(const std::vector<Frame>& frames, const Vec& p, glm::dvec2 nv, double f0, Vec& g, Mat& h,
                      std::vector<double>& scratch) {
    auto f = [&](int a, double da, int b, double db) {
        Vec q = p;
        q[a] += da;
        if (b >= 0) q[b] += db;
        return total(frames, q, nv, scratch);
    };
    const double e = kStep;
    for (int a = 0; a < kParams; ++a) {
        const double fp = f(a, e, -1, 0), fm = f(a, -e, -1, 0);
        g[a] = (fp - fm) / (2 * e);
        h[a * kParams + a] = (fp - 2 * f0 + fm) / (e * e);
        for (int b = 0; b < a; ++b) {
            const double v = (f(a, e, b, e) - f(a, e, b, -e) - f(a, -e, b, e) + f(a, -e, b, -e)) / (4 * e * e);
            h[a * kParams + b] = h[b * kParams + a] = v;
        }
    }
}

struct FitOutcome {
    Vec p{};
    Mat hessian{};
    double nll = 0.0;
    int iterations = 0;
    bool converged = false;
};

// Damped Newton (Levenberg) on the numeric Hessian: robust far from the optimum (the damping
// makes it gradient descent), quadratic near it; each step must lower the likelihood.
FitOutcome fit(const std::vector<Frame>& frames, Vec p, glm::dvec2 nv) {
    FitOutcome out;
    std::vector<double> scratch;
    double f = total(frames, p, nv, scratch);
    double lambda = 1e-3;
    Vec g{};
    Mat h{};
    for (int it = 0; it < 200; ++it) {
        out.iterations = it;
        gradient_hessian(frames, p, nv, f, g, h, scratch);
        // Converged when the Newton decrement gᵀH⁻¹g (twice the predicted gain) is negligible.
        {
            Mat m = h;
            Vec d = g;
            if (cholesky(m.data(), kParams)) {
                cholesky_solve(m.data(), kParams, d.data());
                double dec = 0.0;
                for (int a = 0; a < kParams; ++a) dec += g[a] * d[a];
                if (dec < 1e-7) {
                    out.converged = true;
                    break;
                }
            }
        }
        double hmax = 0.0;
        for (int a = 0; a < kParams; ++a) hmax = std::max(hmax, std::abs(h[a * kParams + a]));
        bool stepped = false;
        for (int tries = 0; tries < 40 && !stepped; ++tries) {
            Mat m = h;
            // Marquardt's scaling: each parameter damped by its own curvature (a collapsed axis's
            // log-diagonal has almost none, and would crawl under the mean's).
            for (int a = 0; a < kParams; ++a)
                m[a * kParams + a] += lambda * std::max(std::abs(h[a * kParams + a]), 1e-9 * hmax + 1e-300);
            Vec d;
            for (int a = 0; a < kParams; ++a) d[a] = -g[a];
            if (cholesky(m.data(), kParams)) {
                cholesky_solve(m.data(), kParams, d.data());
                Vec q = p;
                for (int a = 0; a < kParams; ++a) q[a] += d[a];
                const double fq = total(frames, q, nv, scratch);
                if (fq < f) {
                    // A near-undamped step that no longer changes the likelihood: the optimum
                    // along a flat direction (an axis that does not move) is reached.
                    // (A log-likelihood change of 1e-7 is far below any statistical meaning.)
                    if (f - fq < 1e-7 && lambda < 1.0) out.converged = true;
                    p = q;
                    f = fq;
                    lambda = std::max(lambda * 0.2, 1e-12);
                    stepped = true;
                    break;
                }
            }
            lambda *= 10.0;
        }
        if (!stepped) {
            // No step lowers the likelihood: at the optimum to rounding if the gradient is small
            // against the curvature (a flat direction, e.g. an axis that does not move).
            double gmax = 0.0;
            for (double v : g) gmax = std::max(gmax, std::abs(v));
            out.converged = gmax < 1e-4 * (1.0 + hmax);
            break;
        }
        if (out.converged) break;
    }
    gradient_hessian(frames, p, nv, f, g, h, scratch);
    out.p = p;
    out.hessian = h;
    out.nll = f;
    return out;
}

glm::dvec3 on_plane_through(const Frame& fr, const glm::dvec3& point) {
    const glm::dvec3 n = fr.view.central_axis();
    const double t = glm::dot(point - fr.ray.origin_mm, n) / glm::dot(fr.ray.dir, n);
    return fr.ray.origin_mm + t * fr.ray.dir;
}

double percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    if (v.empty()) return 0.0;
    const double x = q * double(v.size() - 1);
    const std::size_t i = std::size_t(x);
    const double f = x - double(i);
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// Moments, correlation and 5–95 % ranges of the trajectory's positions.
void sample_moments(Motion3dResult& res, bool moments_too) {
    const auto& t = res.trajectory;
    if (t.empty()) return;
    if (moments_too) {
        glm::dvec3 m(0.0);
        for (const auto& p : t) m += p.position_mm;
        m /= double(t.size());
        glm::dmat3 c(0.0);
        for (const auto& p : t) {
            const glm::dvec3 d = p.position_mm - m;
            c += glm::outerProduct(d, d);
        }
        res.mean_mm = m;
        res.covariance_mm2 = c / double(t.size());
    }
    for (int a = 0; a < 3; ++a) {
        std::vector<double> v;
        v.reserve(t.size());
        for (const auto& p : t) v.push_back(p.position_mm[a]);
        res.range_5_95_mm[a] = glm::dvec2(percentile(v, 0.05), percentile(v, 0.95));
    }
    for (int a = 0; a < 3; ++a) res.sd_mm[a] = std::sqrt(std::max(0.0, res.covariance_mm2[a][a]));
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            const double d = res.sd_mm[a] * res.sd_mm[b];
            res.correlation[a][b] = a == b ? 1.0 : d > 0.0 ? std::clamp(res.covariance_mm2[a][b] / d, -1.0, 1.0) : 0.0;
        }
}

// Gaussian kernel over time neighbours (distance in seconds, or in frames without times); a
// gap (an excluded frame, a pause) ends the run.
void smooth_trajectory(std::vector<Motion3dPoint>& t, bool by_time, double sd) {
    if (!(sd > 0.0)) return;
    std::vector<glm::dvec3> out(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) {
        glm::dvec3 s(0.0);
        double w = 0.0;
        auto add = [&](std::size_t j) {
            const double d = (by_time ? t[j].time_s - t[i].time_s : double(j) - double(i)) / sd;
            if (std::abs(d) > 3.0) return false;
            const double wk = std::exp(-0.5 * d * d);
            s += wk * t[j].position_mm;
            w += wk;
            return true;
        };
        add(i);
        for (std::size_t j = i; j > 0 && t[j].continues && add(j - 1); --j) {
        }
        for (std::size_t j = i + 1; j < t.size() && t[j].continues && add(j); ++j) {
        }
        out[i] = s / w;
    }
    for (std::size_t i = 0; i < t.size(); ++i) t[i].position_mm = out[i];
}

}  // namespace

std::string to_string(Motion3dMethod m) {
    switch (m) {
    case Motion3dMethod::Poulsen: return "poulsen";
    case Motion3dMethod::PoulsenSmoothed: return "poulsen-smoothed";
    case Motion3dMethod::IsoPlane: return "iso-plane";
    }
    return "?";
}

Motion3dMethod parse_motion3d_method(const std::string& s) {
    for (Motion3dMethod m : {Motion3dMethod::Poulsen, Motion3dMethod::PoulsenSmoothed, Motion3dMethod::IsoPlane})
        if (s == to_string(m)) return m;
    throw UsageError("motion3d method '" + s + "' is not poulsen, poulsen-smoothed or iso-plane");
}

std::string to_string(Motion3dStatus s) {
    switch (s) {
    case Motion3dStatus::Ok: return "ok";
    case Motion3dStatus::TooFewFrames: return "too_few_frames";
    case Motion3dStatus::NarrowArc: return "narrow_arc";
    case Motion3dStatus::NotConverged: return "not_converged";
    }
    return "?";
}

bool project_with_jacobian(const ViewGeometry& v, const glm::dvec3& x, glm::dvec2& cr, glm::dmat3x2& jac) {
    const glm::dvec3 n = v.central_axis();
    const glm::dvec3 d = x - v.source_mm;
    const double along = glm::dot(d, n);
    if (!(along > 1e-9)) return false;
    const double dist = glm::dot(v.detector_centre_mm - v.source_mm, n);
    const double k = dist / along;
    const glm::dvec3 rel = v.source_mm + k * d - v.detector_centre_mm;
    cr.x = glm::dot(rel, v.u_axis) / v.pixel_u_mm + 0.5 * (v.cols - 1);
    cr.y = glm::dot(rel, v.v_axis) / v.pixel_v_mm + 0.5 * (v.rows - 1);
    // hit = s + k(x) d: d hit/dx = k (I − d nᵀ / along); rows are û and v̂ over the pixel size.
    const glm::dvec3 ju = k * (v.u_axis - (glm::dot(d, v.u_axis) / along) * n) / v.pixel_u_mm;
    const glm::dvec3 jv = k * (v.v_axis - (glm::dot(d, v.v_axis) / along) * n) / v.pixel_v_mm;
    for (int c = 0; c < 3; ++c) {
        jac[c][0] = ju[c];
        jac[c][1] = jv[c];
    }
    return true;
}

glm::dvec3 most_probable_on_ray(const Ray& ray, const glm::dvec3& mean, const glm::dmat3& cov) {
    // Maximise −½ (s + t d − m)ᵀ Σ⁻¹ (s + t d − m) over t: t = dᵀΣ⁻¹(m − s) / dᵀΣ⁻¹d.
    const glm::dmat3 inv = glm::inverse(cov);
    const glm::dvec3 wd = inv * ray.dir;
    const double t = glm::dot(wd, mean - ray.origin_mm) / glm::dot(wd, ray.dir);
    return ray.origin_mm + t * ray.dir;
}

bool ray_intersection(const std::vector<Ray>& rays, glm::dvec3& point) {
    glm::dmat3 m(0.0);
    glm::dvec3 b(0.0);
    for (const Ray& r : rays) {
        const glm::dmat3 p = glm::dmat3(1.0) - glm::outerProduct(r.dir, r.dir);
        m += p;
        b += p * r.origin_mm;
    }
    if (rays.empty()) return false;
    double a[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a[r * 3 + c] = m[c][r] / double(rays.size());
    // Nearly parallel rays: the smallest eigenvalue of mean(I − d dᵀ) is ~0.
    for (int i = 0; i < 3; ++i) a[i * 3 + i] -= 1e-9;
    if (!cholesky(a, 3)) return false;
    point = glm::inverse(m) * b;
    return std::isfinite(point.x) && std::isfinite(point.y) && std::isfinite(point.z);
}

namespace {

// Times: a scan without them (all zero) is ordered by acquisition, i.e. by angle.
bool has_times(const CbctGeometry& g) {
    for (const ProjectionEntry& p : g.projections)
        if (p.time_s != 0.0 && std::isfinite(p.time_s)) return true;
    return false;
}

// The observations checked (in the geometry, finite, each projection once) and in time order.
std::vector<Motion3dObservation> checked_in_order(const CbctGeometry& g, std::vector<Motion3dObservation> obs,
                                                  bool time_ordered) {
    std::vector<bool> seen(g.projections.size(), false);
    for (const auto& o : obs) {
        if (o.projection >= g.projections.size())
            throw std::invalid_argument("motion3d: projection " + std::to_string(o.projection) + " is not in the geometry");
        if (!std::isfinite(o.u_px) || !std::isfinite(o.v_px))
            throw std::invalid_argument("motion3d: non-finite position at projection " + std::to_string(o.projection));
        if (seen[o.projection])
            throw std::invalid_argument("motion3d: projection " + std::to_string(o.projection) + " given twice");
        seen[o.projection] = true;
    }
    std::stable_sort(obs.begin(), obs.end(), [&](const Motion3dObservation& a, const Motion3dObservation& b) {
        if (time_ordered && g.projections[a.projection].time_s != g.projections[b.projection].time_s)
            return g.projections[a.projection].time_s < g.projections[b.projection].time_s;
        return a.projection < b.projection;
    });
    return obs;
}

// The frames of the observations and which continue their predecessor.
struct Frames {
    std::vector<Frame> frames;
    std::vector<bool> continues;
};
Frames build_frames(const CbctGeometry& g, const std::vector<Motion3dObservation>& obs, bool time_ordered) {
    Frames fr;
    fr.frames.reserve(obs.size());
    for (const auto& o : obs) {
        Frame f;
        f.view = ViewGeometry::make(g, o.projection);
        f.cr = glm::dvec2(o.u_px, o.v_px);
        f.ray = f.view.ray_through(o.u_px, o.v_px);
        fr.frames.push_back(f);
    }
    // Neighbours in time: consecutive projections, and (with times) no pause longer than
    // 1.5 median frame intervals. Smoothing and plots never reach across a gap.
    fr.continues.assign(obs.size(), false);
    double median_dt = 0.0;
    if (time_ordered && obs.size() > 1) {
        std::vector<double> dts;
        for (std::size_t i = 1; i < obs.size(); ++i)
            dts.push_back(g.projections[obs[i].projection].time_s - g.projections[obs[i - 1].projection].time_s);
        median_dt = percentile(dts, 0.5);
    }
    for (std::size_t i = 1; i < obs.size(); ++i) {
        const auto &a = g.projections[obs[i - 1].projection], &b = g.projections[obs[i].projection];
        bool next = obs[i].projection == obs[i - 1].projection + 1;
        if (time_ordered) next = next && (b.time_s - a.time_s) <= 1.5 * median_dt;
        fr.continues[i] = next;
    }
    return fr;
}

// One trajectory point per observation at position_of(i).
template <class PositionOf>
std::vector<Motion3dPoint> trajectory_points(const CbctGeometry& g, const std::vector<Motion3dObservation>& obs,
                                             const Frames& fr, PositionOf position_of) {
    std::vector<Motion3dPoint> t;
    for (std::size_t i = 0; i < obs.size(); ++i) {
        Motion3dPoint pt;
        pt.projection = obs[i].projection;
        pt.time_s = g.projections[pt.projection].time_s;
        pt.angle_deg = g.projections[pt.projection].angle_deg;
        pt.position_mm = position_of(i);
        pt.continues = fr.continues[i];
        t.push_back(pt);
    }
    return t;
}

// The naive baseline (every ray cut by the plane through the planned position), with why.
Motion3dResult& iso_plane(Motion3dResult& res, Motion3dStatus status, const std::string& why, const CbctGeometry& g,
                          const std::vector<Motion3dObservation>& obs, const Frames& fr, const glm::dvec3& planned) {
    res.status = status;
    res.message = why;
    res.method = Motion3dMethod::IsoPlane;
    res.trajectory = trajectory_points(g, obs, fr, [&](std::size_t i) { return on_plane_through(fr.frames[i], planned); });
    res.mean_mm = planned;
    sample_moments(res, true);
    return res;
}

// Depth is observable only when the rays' directions spread: smallest eigenvalue of
// mean(I − d dᵀ) is ~arc²/12 for an arc of directions (radians).
bool directions_span(const std::vector<Frame>& frames, double min_arc_deg) {
    glm::dmat3 m(0.0);
    for (const Frame& f : frames) m += glm::dmat3(1.0) - glm::outerProduct(f.ray.dir, f.ray.dir);
    double a[9];
    const double arc = min_arc_deg * M_PI / 180.0, thr = arc * arc / 12.0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a[r * 3 + c] = m[c][r] / double(frames.size()) - (r == c ? thr : 0.0);
    return cholesky(a, 3);
}

// Start: Σ by moments, E[r rᵀ] = J Σ Jᵀ + noise, linear least squares in Σ's 6 entries,
// then its diagonal (floored) so the start is positive definite.
glm::dmat3 start_covariance(const std::vector<Frame>& frames, const glm::dvec3& mean0, glm::dvec2 nv) {
    glm::dmat3 cov0(0.0);
    std::array<double, 36> ata{};
    std::array<double, 6> atb{};
    for (const Frame& f : frames) {
        glm::dvec2 cr;
        glm::dmat3x2 j;
        if (!project_with_jacobian(f.view, mean0, cr, j)) continue;
        const glm::dvec2 r = f.cr - cr;
        const double obs3[3] = {r.x * r.x - nv.x, r.x * r.y, r.y * r.y - nv.y};
        const int pa[6] = {0, 1, 2, 0, 0, 1}, pb[6] = {0, 1, 2, 1, 2, 2};
        for (int e = 0; e < 3; ++e) {
            const int ea = e == 2 ? 1 : 0, eb = e == 0 ? 0 : 1;  // (u,u) (u,v) (v,v)
            double row[6];
            for (int k = 0; k < 6; ++k) {
                const int a = pa[k], b = pb[k];
                row[k] = j[a][ea] * j[b][eb] + (a != b ? j[b][ea] * j[a][eb] : 0.0);
            }
            for (int x = 0; x < 6; ++x) {
                atb[x] += row[x] * obs3[e];
                for (int y = 0; y < 6; ++y) ata[x * 6 + y] += row[x] * row[y];
            }
        }
    }
    double tr = 0.0;
    for (int x = 0; x < 6; ++x) tr += ata[x * 6 + x];
    for (int x = 0; x < 6; ++x) ata[x * 6 + x] += 1e-9 * tr + 1e-30;
    if (cholesky(ata.data(), 6)) cholesky_solve(ata.data(), 6, atb.data());
    else atb.fill(1.0);
    for (int a = 0; a < 3; ++a) cov0[a][a] = std::max(atb[a], 0.25);
    return cov0;
}

// Frames whose squared Mahalanobis residual under the fit exceeds q_max are appended to
// `rejected`; the others are returned.
std::vector<Motion3dObservation> inliers(const FitOutcome& fo, const Frames& fr, const std::vector<Motion3dObservation>& obs,
                                         glm::dvec2 nv, double q_max, std::vector<std::size_t>& rejected) {
    std::vector<Motion3dObservation> kept;
    const glm::dvec3 m(fo.p[0], fo.p[1], fo.p[2]);
    const glm::dmat3 c = covariance_from(fo.p);
    for (std::size_t i = 0; i < fr.frames.size(); ++i) {
        glm::dvec2 cr;
        glm::dmat3x2 j;
        bool out = false;
        if (project_with_jacobian(fr.frames[i].view, m, cr, j)) {
            glm::dmat2 sm = j * c * glm::transpose(j);
            sm[0][0] += nv.x;
            sm[1][1] += nv.y;
            const glm::dvec2 r = fr.frames[i].cr - cr;
            out = glm::dot(r, glm::inverse(sm) * r) > q_max;
        }
        if (out) rejected.push_back(obs[i].projection);
        else kept.push_back(obs[i]);
    }
    return kept;
}

// Each frame's SD from the Gaussian conditioned on its detector position (linearised, noise
// included): Σ − Σ Jᵀ S⁻¹ J Σ.
void ray_sds(const std::vector<Frame>& frames, const glm::dvec3& mean, const glm::dmat3& cov, glm::dvec2 nv,
             std::vector<Motion3dPoint>& trajectory) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
        glm::dvec2 cr;
        glm::dmat3x2 j;
        if (!project_with_jacobian(frames[i].view, mean, cr, j)) continue;
        glm::dmat2 s = j * cov * glm::transpose(j);
        s[0][0] += nv.x;
        s[1][1] += nv.y;
        const glm::dmat3 c = cov - cov * glm::transpose(j) * glm::inverse(s) * j * cov;
        for (int a = 0; a < 3; ++a) trajectory[i].sd_mm[a] = std::sqrt(std::max(0.0, c[a][a]));
    }
}

// H⁻¹ by Cholesky, with a ridge far below the mean's curvature where H is singular (a
// collapsed axis: Σ flat along a line, its log-diagonal without curvature); false if none helps.
bool inverse_hessian(const Mat& hessian, Mat& inv) {
    Mat l = hessian;
    bool factored = false;
    double hmax = 0.0;
    for (int a = 0; a < kParams; ++a) hmax = std::max(hmax, std::abs(hessian[a * kParams + a]));
    for (double ridge = 0.0; !factored && ridge <= 1e-3 * hmax; ridge = ridge == 0.0 ? 1e-12 * hmax : ridge * 10.0) {
        l = hessian;
        for (int a = 0; a < kParams; ++a) l[a * kParams + a] += ridge;
        factored = cholesky(l.data(), kParams);
    }
    if (!factored) return false;
    inv = Mat{};
    for (int c = 0; c < kParams; ++c) {
        Vec e{};
        e[c] = 1.0;
        cholesky_solve(l.data(), kParams, e.data());
        for (int r = 0; r < kParams; ++r) inv[r * kParams + c] = e[r];
    }
    return true;
}

// Uncertainty of the mean: H⁻¹ (model) and H⁻¹ B H⁻¹ with B the outer products of the
// per-frame scores summed over blocks of ~√N consecutive frames (breathing correlates
// neighbouring frames; independent frames would understate it).
void mean_uncertainty(const std::vector<Frame>& frames, const FitOutcome& fo, glm::dvec2 nv, Motion3dResult& res) {
    Mat inv{};
    if (!inverse_hessian(fo.hessian, inv)) return;
    std::vector<std::array<double, kParams>> score(frames.size());
    std::vector<double> tp, tm;
    for (int a = 0; a < kParams; ++a) {
        Vec q = fo.p;
        q[a] += kStep;
        frame_terms(frames, q, nv, tp);
        q[a] -= 2 * kStep;
        frame_terms(frames, q, nv, tm);
        for (std::size_t i = 0; i < frames.size(); ++i) score[i][a] = (tp[i] - tm[i]) / (2 * kStep);
    }
    const std::size_t block = std::max<std::size_t>(1, std::size_t(std::ceil(std::sqrt(double(frames.size())))));
    Mat b{};
    for (std::size_t s0 = 0; s0 < frames.size(); s0 += block) {
        Vec gsum{};
        for (std::size_t i = s0; i < std::min(frames.size(), s0 + block); ++i)
            for (int a = 0; a < kParams; ++a) gsum[a] += score[i][a];
        for (int x = 0; x < kParams; ++x)
            for (int y = 0; y < kParams; ++y) b[x * kParams + y] += gsum[x] * gsum[y];
    }
    for (int a = 0; a < 3; ++a) {
        double v = 0.0;
        for (int x = 0; x < kParams; ++x)
            for (int y = 0; y < kParams; ++y) v += inv[a * kParams + x] * b[x * kParams + y] * inv[y * kParams + a];
        res.mean_uncertainty_mm[a] = std::sqrt(std::max(0.0, v));
        res.mean_uncertainty_model_mm[a] = std::sqrt(std::max(0.0, inv[a * kParams + a]));
    }
}

}  // namespace

Motion3dResult estimate_motion3d(const CbctGeometry& g, const std::vector<Motion3dObservation>& obs_in,
                                 const glm::dvec3& planned, const Motion3dOptions& opt) {
    Motion3dResult res;
    res.method = opt.method;
    res.time_ordered = has_times(g);
    std::vector<Motion3dObservation> obs = checked_in_order(g, obs_in, res.time_ordered);
    Frames fr = build_frames(g, obs, res.time_ordered);
    res.frames_used = obs.size();
    auto baseline = [&](Motion3dStatus status, const std::string& why) -> Motion3dResult& {
        return iso_plane(res, status, why, g, obs, fr, planned);
    };

    if (opt.method == Motion3dMethod::IsoPlane)
        return obs.empty() ? baseline(Motion3dStatus::TooFewFrames, "no trusted frames") : baseline(Motion3dStatus::Ok, "");
    if (obs.size() < opt.min_frames)
        return baseline(Motion3dStatus::TooFewFrames, std::to_string(obs.size()) + " trusted frames, " +
                                                          std::to_string(opt.min_frames) + " needed for the 3D fit");
    if (!directions_span(fr.frames, opt.min_arc_deg))
        return baseline(Motion3dStatus::NarrowArc, "the projections span less than " + std::to_string(int(opt.min_arc_deg)) +
                                                       " degrees of gantry angle: depth is not observable");
    std::vector<Ray> rays;
    for (const Frame& f : fr.frames) rays.push_back(f.ray);
    glm::dvec3 mean0;
    if (!ray_intersection(rays, mean0)) return baseline(Motion3dStatus::NarrowArc, "the rays do not intersect");

    // The noise in detector pixels: mm at the isocentre times the magnification.
    const double mag = g.sid_mm / g.sad_mm;
    const glm::dvec2 nv(std::pow(opt.measurement_sd_mm * mag / g.detector.pixel_u_mm, 2),
                        std::pow(opt.measurement_sd_mm * mag / g.detector.pixel_v_mm, 2));
    Vec p0;
    params_from(mean0, start_covariance(fr.frames, mean0, nv), p0);
    FitOutcome fo = fit(fr.frames, p0, nv);
    // Gross tracking failures reported as trusted (a 20 mm jump) are improbable under the
    // fitted Gaussian: frames whose squared Mahalanobis residual exceeds the chi-square(2)
    // quantile of outlier_p leave, and the fit is redone from where it was (a few rounds).
    const double q_max = opt.outlier_p > 0.0 ? -2.0 * std::log(opt.outlier_p) : std::numeric_limits<double>::infinity();
    for (int round = 0; round < 5 && fo.converged; ++round) {
        std::vector<Motion3dObservation> kept = inliers(fo, fr, obs, nv, q_max, res.rejected);
        if (kept.size() == obs.size() || kept.size() < opt.min_frames) break;
        obs = std::move(kept);
        fr = build_frames(g, obs, res.time_ordered);
        res.frames_used = obs.size();
        fo = fit(fr.frames, fo.p, nv);
    }
    std::sort(res.rejected.begin(), res.rejected.end());
    const glm::dvec3 mean(fo.p[0], fo.p[1], fo.p[2]);
    const glm::dmat3 cov = covariance_from(fo.p);
    bool finite = std::isfinite(fo.nll);
    for (double v : fo.p) finite = finite && std::isfinite(v);
    if (!fo.converged || !finite)
        return baseline(Motion3dStatus::NotConverged, "the likelihood fit did not converge in " +
                                                          std::to_string(fo.iterations) + " iterations");
    res.status = Motion3dStatus::Ok;
    res.iterations = fo.iterations;
    res.neg_log_likelihood = fo.nll;
    res.mean_mm = mean;
    res.covariance_mm2 = cov;

    // Each frame: the most probable point on its ray, on Σ plus the measurement noise (mm²):
    // breathing often moves two axes as one, and the fitted Σ is then flat across that line;
    // the rays' slight divergence would otherwise let that overconfident direction pick the depth.
    const glm::dmat3 cov_reg = cov + glm::dmat3(std::max(opt.measurement_sd_mm * opt.measurement_sd_mm, 1e-9));
    res.trajectory = trajectory_points(g, obs, fr, [&](std::size_t i) { return most_probable_on_ray(fr.frames[i].ray, mean, cov_reg); });
    ray_sds(fr.frames, mean, cov, nv, res.trajectory);
    if (opt.method == Motion3dMethod::PoulsenSmoothed) smooth_trajectory(res.trajectory, res.time_ordered, res.time_ordered ? opt.smooth_sd_s : opt.smooth_sd_frames);
    sample_moments(res, false);
    mean_uncertainty(fr.frames, fo, nv, res);
    return res;
}

}  // namespace lt
