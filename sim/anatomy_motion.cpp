#include "sim/anatomy_motion.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/parallel.h"

namespace lt::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Landmarks of the thorax (sim/phantom_thorax.cpp): inner thoracic wall, spine, lung apex.
constexpr double kWallCy = 5.0, kWallA = 146.0, kWallB = 92.0;
constexpr double kSpineCy = 55.0, kSpineR = 48.0;
constexpr double kDomeZ = -60.0, kApexZ = 150.0;  // full excursion from the liver dome down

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

glm::dvec3 anatomy_displacement_mm(const glm::dvec3& p, double s, const AnatomyMotionParams& m) {
    // Inside the thoracic wall (ribs and wall stay), away from the spine, fading from the
    // diaphragm (full excursion) to the apex (none): lung, vessels, heart, liver, abdomen.
    const double rho_w = std::hypot(p.x / kWallA, (p.y - kWallCy) / kWallB);
    const double rho_s = std::hypot(p.x / kSpineR, (p.y - kSpineCy) / kSpineR);
    const double inner = (1.0 - smoothstep(0.86, 0.97, rho_w)) * smoothstep(1.0, 1.35, rho_s);
    const double g = std::clamp((kApexZ - p.z) / (kApexZ - kDomeZ), 0.0, 1.0);
    // The anterior chest wall rises (moves anteriorly) with inhale, below the clavicles.
    const double anterior = smoothstep(-45.0, -95.0, p.y) * (1.0 - smoothstep(110.0, 160.0, p.z));
    glm::dvec3 d(0.0);
    d.z = -m.diaphragm_gain * g * inner * s;
    d.y = -(m.lung_ap_gain * g * inner + m.chest_gain * anterior) * s;
    return d;
}

double breathing_state_mm(const BreathingTrace& trace, double t, const AnatomyMotionParams& m) {
    return -trace.displacement_mm(t - m.lag_s).z;
}

double heart_contraction(double t, const AnatomyMotionParams& m) {
    const double phase = t / m.heart_period_s + m.heart_phase;
    return 0.5 * (1.0 - std::cos(2.0 * kPi * phase));
}

VolumeF warp_to_state(const VolumeF& v, double s, const AnatomyMotionParams& m) {
    VolumeF out(v.grid, 0.0f);
    parallel_for(v.grid.size[2], [&](int kb, int ke) {
        for (int k = kb; k < ke; ++k)
            for (int j = 0; j < v.grid.size[1]; ++j)
                for (int i = 0; i < v.grid.size[0]; ++i) {
                    const glm::dvec3 p = v.grid.index_to_world(glm::dvec3(i, j, k));
                    const glm::dvec3 d = anatomy_displacement_mm(p, s, m);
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
    // The voxels the field moves (at a unit state: the field is linear in s) and their box.
    std::vector<std::uint8_t> moves(mu.voxels.size(), 0);
    int lo[3] = {n[0], n[1], n[2]}, hi[3] = {-1, -1, -1};
    double max_d = 0.0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const glm::dvec3 d = anatomy_displacement_mm(mu.grid.index_to_world(glm::dvec3(i, j, k)), 1.0, m);
                if (d == glm::dvec3(0.0)) continue;
                moves[mu.index(i, j, k)] = 1;
                max_d = std::max(max_d, glm::length(d));
                const int idx[3] = {i, j, k};
                for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], idx[a]), hi[a] = std::max(hi[a], idx[a]);
            }
    VolumeF rest = mu;
    for (std::size_t q = 0; q < rest.voxels.size(); ++q)
        if (moves[q]) rest.voxels[q] = 0.0f;
    rest_ = std::make_unique<StaticProjector>(rest, step_vox);
    if (hi[0] < lo[0]) {
        crop_.size = {0, 0, 0};
    } else {
        crop_ = mu.grid;
        crop_.size = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
        crop_.origin_mm = mu.grid.index_to_world(glm::dvec3(lo[0], lo[1], lo[2]));
        moves_.resize(crop_.voxel_count());
        for (int k = 0; k < crop_.size[2]; ++k)
            for (int j = 0; j < crop_.size[1]; ++j)
                for (int i = 0; i < crop_.size[0]; ++i)
                    moves_[(std::size_t(k) * crop_.size[1] + j) * crop_.size[0] + i] =
                        moves[mu.index(i + lo[0], j + lo[1], k + lo[2])];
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

std::unique_ptr<StaticProjector> BreathingAnatomy::moving(int k) const {
    VolumeF v(crop_, 0.0f);
    const double s = state_mm(k);
    parallel_for(crop_.size[2], [&](int kb, int ke) {
        for (int kk = kb; kk < ke; ++kk)
            for (int j = 0; j < crop_.size[1]; ++j)
                for (int i = 0; i < crop_.size[0]; ++i) {
                    const std::size_t q = v.index(i, j, kk);
                    if (!moves_[q]) continue;
                    const glm::dvec3 p = crop_.index_to_world(glm::dvec3(i, j, kk));
                    v.voxels[q] = sample(mu_, mu_.grid.world_to_index(p - anatomy_displacement_mm(p, s, m_)));
                }
    });
    return std::make_unique<StaticProjector>(v, step_vox_);
}

void BreathingAnatomy::add_heartbeat(const ViewGeometry& view, double s, double t, float delta_mu,
                                     ImageF& img) const {
    const double shrink = m_.heart_amplitude_mm * heart_contraction(t, m_);
    if (!(shrink > 0.0)) return;
    const glm::dvec3 c = heart_centre_mm() + anatomy_displacement_mm(heart_centre_mm(), s, m_);
    const glm::dvec3 r = heart_radii_mm(), rs = r - shrink;
    for (int row = 0; row < view.rows; ++row)
        for (int col = 0; col < view.cols; ++col) {
            const glm::dvec3 b = view.pixel_to_world(col, row);
            const double lost = ellipsoid_chord_mm(view.source_mm, b, c, r) - ellipsoid_chord_mm(view.source_mm, b, c, rs);
            if (lost > 0.0) img.at(col, row) -= float(delta_mu * lost);
        }
}

}  // namespace lt::sim
