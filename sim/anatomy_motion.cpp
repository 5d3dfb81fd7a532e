#include "sim/anatomy_motion.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/errors.h"
#include "core/parallel.h"

namespace lt::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Landmarks of the thorax (sim/phantom_thorax.cpp): inner thoracic wall, an ellipse holding
// the vertebrae with their processes, the liver dome and the lung apex.
constexpr double kWallCy = 5.0, kWallA = 146.0, kWallB = 92.0;
constexpr double kSpineCy = 60.0, kSpineA = 34.0, kSpineB = 50.0, kRibNeckY = 66.0;
constexpr double kDomeZ = -60.0, kApexZ = 150.0;

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// Trilinear sample at index coordinates, zero outside the grid.
float sample(const VolumeF& v, const glm::dvec3& ijk) {
    const auto& n = v.grid.size;
    const double x = std::floor(ijk.x), y = std::floor(ijk.y), z = std::floor(ijk.z);
    const int i = int(x), j = int(y), k = int(z);
    const double fx = ijk.x - x, fy = ijk.y - y, fz = ijk.z - z;
    double acc = 0.0;
    for (int c = 0; c < 8; ++c) {
        const int ii = i + (c & 1), jj = j + ((c >> 1) & 1), kk = k + ((c >> 2) & 1);
        if (ii < 0 || jj < 0 || kk < 0 || ii >= n[0] || jj >= n[1] || kk >= n[2]) continue;
        const double w = ((c & 1) ? fx : 1.0 - fx) * (((c >> 1) & 1) ? fy : 1.0 - fy) * (((c >> 2) & 1) ? fz : 1.0 - fz);
        acc += w * v.at(ii, jj, kk);
    }
    return float(acc);
}

// Chord (mm) of segment a→b through the ellipsoid (centre c, semi-axes r, axis-aligned).
double ellipsoid_chord_mm(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& r) {
    const glm::dvec3 o = (a - c) / r, d = (b - a) / r;
    const double qa = glm::dot(d, d), qb = glm::dot(o, d), qc = glm::dot(o, o) - 1.0;
    const double disc = qb * qb - qa * qc;
    if (!(disc > 0.0)) return 0.0;
    const double h = std::sqrt(disc);
    const double t0 = std::max(0.0, (-qb - h) / qa), t1 = std::min(1.0, (-qb + h) / qa);
    return t1 > t0 ? (t1 - t0) * glm::length(b - a) : 0.0;
}

}  // namespace

glm::dvec3 diaphragm_dome_mm() { return {-45.0, 10.0, -60.0}; }
glm::dvec3 heart_centre_mm() { return {15.0, -35.0, -25.0}; }
glm::dvec3 heart_radii_mm() { return {62.0, 48.0, 55.0}; }

namespace {

double si_gain(double z, const AnatomyMotionParams& m) {
    // Piecewise linear: none at the apex, the trace's own excursion at the reference level
    // (the lung around the tumour moves as the tumour does), diaphragm_gain at the dome and below.
    const double ref = std::clamp(m.reference_z_mm, kDomeZ + 20.0, kApexZ - 20.0);
    if (z >= kApexZ) return 0.0;
    if (z >= ref) return (kApexZ - z) / (kApexZ - ref);
    if (z >= kDomeZ) return 1.0 + (m.diaphragm_gain - 1.0) * (ref - z) / (ref - kDomeZ);
    return m.diaphragm_gain;
}

}  // namespace

glm::dvec3 unit_displacement_mm(const glm::dvec3& p, const AnatomyMotionParams& m) {
    // Inside the thoracic wall (ribs and wall stay) and away from the spine: lung with its
    // vessels, heart, liver and abdomen, by the superior-inferior profile.
    const double rho_w = std::hypot(p.x / kWallA, (p.y - kWallCy) / kWallB);
    const double rho_s = std::hypot(p.x / kSpineA, (p.y - kSpineCy) / kSpineB);
    // The posterior band behind y = 66 mm holds the ribs' necks where they leave the spine.
    const double inner = (1.0 - smoothstep(0.86, 0.97, rho_w)) * smoothstep(1.0, 1.3, rho_s) *
                         (1.0 - smoothstep(kRibNeckY - 18.0, kRibNeckY, p.y));
    const double g = si_gain(p.z, m);
    // The anterior chest wall rises (moves anteriorly) with inhale, below the clavicles.
    const double anterior = smoothstep(-45.0, -95.0, p.y) * (1.0 - smoothstep(110.0, 160.0, p.z));
    return {0.0, -(m.lung_ap_gain * g * inner + m.chest_gain * anterior), -g * inner};
}

double lag_weight(const glm::dvec3& p, const AnatomyMotionParams& m) {
    // In phase from 10 mm below the tumour's level up; lagging from the liver dome down.
    const double ref = std::clamp(m.reference_z_mm, kDomeZ + 20.0, kApexZ - 20.0);
    return smoothstep(ref - 10.0, kDomeZ, p.z);
}

glm::dvec3 anatomy_displacement_mm(const glm::dvec3& p, double s0, double s1, const AnatomyMotionParams& m) {
    const double lam = lag_weight(p, m);
    return unit_displacement_mm(p, m) * ((1.0 - lam) * s0 + lam * s1);
}

double lung_state_mm(const BreathingTrace& trace, double t) { return -trace.displacement_mm(t).z; }

double diaphragm_state_mm(const BreathingTrace& trace, double t, const AnatomyMotionParams& m) {
    return -trace.displacement_mm(t - m.lag_s).z;
}

double heart_contraction(double t, const AnatomyMotionParams& m) {
    const double phase = t / m.heart_period_s + m.heart_phase;
    return 0.5 * (1.0 - std::cos(2.0 * kPi * phase));
}

VolumeF warp_to_state(const VolumeF& v, double s0, double s1, const AnatomyMotionParams& m) {
    VolumeF out(v.grid, 0.0f);
    parallel_for(v.grid.size[2], [&](int kb, int ke) {
        for (int k = kb; k < ke; ++k)
            for (int j = 0; j < v.grid.size[1]; ++j)
                for (int i = 0; i < v.grid.size[0]; ++i) {
                    const glm::dvec3 p = v.grid.index_to_world(glm::dvec3(i, j, k));
                    const glm::dvec3 d = anatomy_displacement_mm(p, s0, s1, m);
                    out.at(i, j, k) = d == glm::dvec3(0.0) ? v.at(i, j, k) : sample(v, v.grid.world_to_index(p - d));
                }
    });
    return out;
}

BreathingAnatomy::BreathingAnatomy(const VolumeF& mu, const AnatomyMotionParams& m, double s_min, double s_max,
                                   double step_vox)
    : m_(m), step_vox_(step_vox), mu_(mu) {
    if (mu.grid.direction != glm::dmat3(1.0)) throw UsageError("breathing anatomy needs an axis-aligned grid");
    if (!(m.max_step_mm > 0.0)) throw UsageError("the phase volumes' step must be positive");
    const auto& n = mu.grid.size;
    // Where the field moves anything (it is linear in the states), the families' weights and
    // boxes; the rest is projected once.
    std::vector<std::uint8_t> moves(mu.voxels.size(), 0);
    int lo[2][3], hi[2][3];
    for (int f = 0; f < 2; ++f)
        for (int a = 0; a < 3; ++a) lo[f][a] = n[a], hi[f][a] = -1;
    double max_d = 0.0;
    std::mutex box_mutex;
    parallel_for(n[2], [&](int kb, int ke) {
        int clo[2][3], chi[2][3];
        for (int f = 0; f < 2; ++f)
            for (int a = 0; a < 3; ++a) clo[f][a] = n[a], chi[f][a] = -1;
        double cmax = 0.0;
        for (int k = kb; k < ke; ++k)
            for (int j = 0; j < n[1]; ++j)
                for (int i = 0; i < n[0]; ++i) {
                    const glm::dvec3 p = mu.grid.index_to_world(glm::dvec3(i, j, k));
                    const glm::dvec3 d = unit_displacement_mm(p, m);
                    if (d == glm::dvec3(0.0)) continue;
                    moves[mu.index(i, j, k)] = 1;
                    cmax = std::max(cmax, glm::length(d));
                    const double lam = lag_weight(p, m);
                    const int idx[3] = {i, j, k};
                    for (int f = 0; f < 2; ++f) {
                        if ((f == 0 ? 1.0 - lam : lam) <= 0.0) continue;
                        for (int a = 0; a < 3; ++a) clo[f][a] = std::min(clo[f][a], idx[a]), chi[f][a] = std::max(chi[f][a], idx[a]);
                    }
                }
        const std::lock_guard<std::mutex> lock(box_mutex);
        max_d = std::max(max_d, cmax);
        for (int f = 0; f < 2; ++f)
            for (int a = 0; a < 3; ++a) lo[f][a] = std::min(lo[f][a], clo[f][a]), hi[f][a] = std::max(hi[f][a], chi[f][a]);
    }, 4);
    VolumeF rest = mu;
    for (std::size_t q = 0; q < rest.voxels.size(); ++q)
        if (moves[q]) rest.voxels[q] = 0.0f;
    rest_ = std::make_unique<StaticProjector>(rest, step_vox);
    for (int f = 0; f < 2; ++f) {
        Family& fam = families_[std::size_t(f)];
        if (hi[f][0] < lo[f][0]) continue;  // empty: crop size stays 0
        fam.crop = mu.grid;
        fam.crop.size = {hi[f][0] - lo[f][0] + 1, hi[f][1] - lo[f][1] + 1, hi[f][2] - lo[f][2] + 1};
        fam.crop.origin_mm = mu.grid.index_to_world(glm::dvec3(lo[f][0], lo[f][1], lo[f][2]));
        fam.lo = glm::ivec3(lo[f][0], lo[f][1], lo[f][2]);
        const std::size_t n_crop = fam.crop.voxel_count();
        fam.unit_dj.assign(n_crop, 0.0f);
        fam.unit_dk.assign(n_crop, 0.0f);
        fam.weight.assign(n_crop, 0.0f);
        const GridGeometry& c = fam.crop;
        parallel_for(c.size[2], [&](int kb, int ke) {
            for (int k = kb; k < ke; ++k)
                for (int j = 0; j < c.size[1]; ++j)
                    for (int i = 0; i < c.size[0]; ++i) {
                        const std::size_t q = (std::size_t(k) * c.size[1] + j) * c.size[0] + i;
                        if (!moves[mu.index(i + fam.lo.x, j + fam.lo.y, k + fam.lo.z)]) continue;
                        const glm::dvec3 p = c.index_to_world(glm::dvec3(i, j, k));
                        const double lam = lag_weight(p, m);
                        fam.weight[q] = float(f == 0 ? 1.0 - lam : lam);
                        const glm::dvec3 d = unit_displacement_mm(p, m);
                        fam.unit_dj[q] = float(d.y / mu.grid.spacing_mm.y);
                        fam.unit_dk[q] = float(d.z / mu.grid.spacing_mm.z);
                    }
        }, 4);
    }
    // States: s_min .. s_max in steps that move no voxel more than max_step_mm.
    const double span = std::max(0.0, s_max - s_min);
    const int steps = max_d > 0.0 ? std::max(1, int(std::ceil(span * max_d / m.max_step_mm))) : 1;
    for (int q = 0; q <= steps; ++q) states_mm_.push_back(s_min + span * q / steps);
}

void BreathingAnatomy::bracket(double s, int& k, double& w) const {
    const int last = states() - 1;
    const double span = states_mm_.back() - states_mm_.front();
    const double x = span > 0.0 ? std::clamp((s - states_mm_.front()) / span, 0.0, 1.0) * last : 0.0;
    k = std::min(int(std::floor(x)), last - 1);
    w = x - k;
}

std::unique_ptr<StaticProjector> BreathingAnatomy::moving(int family, int k) const {
    const Family& fam = families_.at(std::size_t(family));
    VolumeF v(fam.crop, 0.0f);
    const double s = state_mm(k);
    const auto& n = mu_.grid.size;
    parallel_for(fam.crop.size[2], [&](int kb, int ke) {
        for (int kk = kb; kk < ke; ++kk)
            for (int j = 0; j < fam.crop.size[1]; ++j)
                for (int i = 0; i < fam.crop.size[0]; ++i) {
                    const std::size_t q = v.index(i, j, kk);
                    if (!(fam.weight[q] > 0.0f)) continue;
                    // The field has no x component: bilinear in (j, k) of the source column.
                    const int ii = i + fam.lo.x;
                    const double y = j + fam.lo.y - s * fam.unit_dj[q], z = kk + fam.lo.z - s * fam.unit_dk[q];
                    const double fy0 = std::floor(y), fz0 = std::floor(z);
                    const int j0 = int(fy0), k0 = int(fz0);
                    const double fy = y - fy0, fz = z - fz0;
                    double acc = 0.0;
                    for (int c = 0; c < 4; ++c) {
                        const int jj = j0 + (c & 1), k1 = k0 + (c >> 1);
                        if (jj < 0 || k1 < 0 || jj >= n[1] || k1 >= n[2]) continue;
                        acc += ((c & 1) ? fy : 1.0 - fy) * ((c >> 1) ? fz : 1.0 - fz) * mu_.at(ii, jj, k1);
                    }
                    v.voxels[q] = float(fam.weight[q] * acc);
                }
    });
    return std::make_unique<StaticProjector>(v, step_vox_);
}

void BreathingAnatomy::add_heartbeat(const ViewGeometry& view, double s0, double s1, double t, float delta_mu,
                                     ImageF& img) const {
    const double shrink = m_.heart_amplitude_mm * heart_contraction(t, m_);
    if (!(shrink > 0.0)) return;
    const glm::dvec3 c = heart_centre_mm() + anatomy_displacement_mm(heart_centre_mm(), s0, s1, m_);
    const glm::dvec3 r = heart_radii_mm(), rs = r - shrink;
    for (int row = 0; row < view.rows; ++row)
        for (int col = 0; col < view.cols; ++col) {
            const glm::dvec3 b = view.pixel_to_world(col, row);
            const double lost = ellipsoid_chord_mm(view.source_mm, b, c, r) - ellipsoid_chord_mm(view.source_mm, b, c, rs);
            if (lost > 0.0) img.at(col, row) -= float(delta_mu * lost);
        }
}

}  // namespace lt::sim
