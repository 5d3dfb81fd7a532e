#include "tracking/track_guard.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace lt {
namespace {

// Solves the symmetric 3x3 system A x = b (Cramer); false when singular.
bool solve3(const glm::dmat3& A, const glm::dvec3& b, glm::dvec3& x) {
    const double det = glm::determinant(A);
    if (!(std::abs(det) > 1e-12)) return false;
    x = glm::inverse(A) * b;
    return true;
}

double frobenius(const glm::dmat3& a, const glm::dmat3& b) {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) s += glm::dot(a[i], b[i]);
    return s;
}

// Projector onto the plane perpendicular to the unit vector d.
glm::dmat3 perpendicular(const glm::dvec3& d) { return glm::dmat3(1.0) - glm::outerProduct(d, d); }

}  // namespace

PeakEvidence peak_evidence(const ImageF& map, glm::ivec2 peak, double exclusion_px, double mm_per_px) {
    PeakEvidence e;
    const int w = map.width, h = map.height;
    if (peak.x < 1 || peak.y < 1 || peak.x >= w - 1 || peak.y >= h - 1) return e;  // no curvature
    const double c0 = map.at(peak.x, peak.y);
    std::vector<float> bg;
    bg.reserve(map.px.size());
    double rival = -1.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double dx = double(x - peak.x), dy = double(y - peak.y);
            const double r = std::sqrt(dx * dx + dy * dy);  // not std::hypot: GLIBC_2.35 (the GPU bundle)
            if (r > 1.5) rival = std::max(rival, double(map.at(x, y)));
            if (r > exclusion_px) bg.push_back(map.at(x, y));
        }
    if (!(c0 > 0.0)) return e;
    e.best = !(rival > c0);
    e.valid = true;
    // A background smaller than the peak's own disc (a narrow corridor: a small motion margin)
    // is mostly the peak's shoulders: nothing to measure the peak against.
    if (double(bg.size()) < std::max(8.0, M_PI * exclusion_px * exclusion_px)) return e;
    e.background = true;
    double s1 = 0.0, s2 = 0.0;
    for (float c : bg) {
        s1 += c;
        s2 += double(c) * c;
    }
    const double mean = s1 / double(bg.size()), sd = std::sqrt(std::max(0.0, s2 / double(bg.size()) - mean * mean));
    // Curvature per pixel squared along u and v, from the neighbours two pixels away (one pixel
    // away is within the sub-pixel peak's own rounding; closer to the map's width than to noise).
    auto curvature = [&](int dx, int dy) {
        const int k = peak.x - 2 * dx >= 0 && peak.x + 2 * dx < w && peak.y - 2 * dy >= 0 && peak.y + 2 * dy < h ? 2 : 1;
        return (2.0 * c0 - map.at(peak.x - k * dx, peak.y - k * dy) - map.at(peak.x + k * dx, peak.y + k * dy)) / double(k * k);
    };
    const double ku = curvature(1, 0), kv = curvature(0, 1);
    constexpr double kFloor = 1e-6;  // a flat background or a flat peak: certain / uncertain, not NaN
    const double sd_eff = std::max(sd, kFloor);
    e.significance = (c0 - mean) / sd_eff;
    const double su = sd_eff / std::sqrt(c0 * std::max(ku, kFloor)), sv = sd_eff / std::sqrt(c0 * std::max(kv, kFloor));
    e.uncertainty_mm = std::sqrt(su * su + sv * sv) * mm_per_px;  // not std::hypot: GLIBC_2.35
    return e;
}

bool TrackGuard::agrees_with_neighbour(glm::dvec2 rel_px, double time_s, double mm_per_px) const {
    if (!has_neighbour_) return true;
    // Two frames are never acquired at the same instant: equal times mean the scan has no clock
    // (all time_s 0), and then only the largest plausible step bounds the change.
    const double dt_s = std::abs(time_s - last_time_s_);
    const double step_mm = std::max(o_.neighbour_mm, o_.max_step_mm);
    const double tol_mm = dt_s > 0.0 ? std::min(std::max(o_.neighbour_mm, o_.max_speed_mm_s * dt_s), step_mm) : step_mm;
    return !(glm::length(rel_px - last_rel_px_) * mm_per_px > tol_mm);
}

bool TrackGuard::within_reach(glm::dvec2 rel_px, double mm_per_px) const {
    return !(glm::length(rel_px - last_rel_px_) * mm_per_px > std::max(o_.neighbour_mm, o_.max_step_mm));
}

bool TrackGuard::model_ready() const {
    if (rays_.size() < std::size_t(std::max(1, o_.model_min_rays))) return false;
    const double span = rays_.back().time_s - rays_.front().time_s;
    const bool timed = rays_.back().time_s != rays_.front().time_s;
    return !timed || std::abs(span) >= o_.model_min_span_s;
}

double TrackGuard::model_distance(const glm::dvec3& a, const glm::dvec3& d) const {
    return model_ready() ? distance(a, d) : 0.0;
}

double TrackGuard::distance(const glm::dvec3& a, const glm::dvec3& d) const {
    const double floor2 = o_.model_floor_mm * o_.model_floor_mm;
    const glm::dvec3 m(1.0 / std::max(var_.x, floor2), 1.0 / std::max(var_.y, floor2), 1.0 / std::max(var_.z, floor2));
    // Smallest (p - mean)^T M (p - mean) over the points p = a + t d of the ray.
    const glm::dvec3 w = mean_ - a;
    const double dmd = glm::dot(d, m * d), dmw = glm::dot(d, m * w);
    const double q = glm::dot(w, m * w) - (dmd > 0.0 ? dmw * dmw / dmd : 0.0);
    return std::sqrt(std::max(0.0, q));
}

void TrackGuard::accept(glm::dvec2 rel_px, double time_s, const glm::dvec3& a, const glm::dvec3& d) {
    has_neighbour_ = true;
    last_rel_px_ = rel_px;
    last_time_s_ = time_s;
    rays_.push_back(Ray{a, glm::normalize(d), time_s});
    if (rays_.size() > std::size_t(std::max(1, o_.model_history))) rays_.pop_front();
    fit();
}

// The point nearest (least squares) to the rays, held to the planned position by one ray's
// weight so that a narrow arc does not leave the depth free; then the variances whose
// projections best explain the rays' residuals (E[r r^T] = P Sigma P, P the ray's perpendicular
// projector). Twice more without the rays then farther than 3 spreads: a few bad frames that
// were trusted must not widen the model until it accepts anything.
void TrackGuard::fit() {
    std::vector<bool> use(rays_.size(), true);
    for (int round = 0; round < 3; ++round) {
        if (round > 0) {
            std::size_t kept = 0;
            for (std::size_t i = 0; i < rays_.size(); ++i) kept += use[i] = !(distance(rays_[i].a, rays_[i].d) > 3.0);
            if (kept < rays_.size() / 2) return;  // most disagree: keep the last fit rather than chase them
        }
        if (!fit_once(use)) return;
    }
}

bool TrackGuard::fit_once(const std::vector<bool>& use) {
    glm::dmat3 A(1.0);
    glm::dvec3 b = planned_mm_;
    for (std::size_t i = 0; i < rays_.size(); ++i) {
        if (!use[i]) continue;
        const glm::dmat3 P = perpendicular(rays_[i].d);
        A += P;
        b += P * rays_[i].a;
    }
    glm::dvec3 mean;
    if (!solve3(A, b, mean)) return false;
    // Spread: lateral (x = y, the rays' depth turns with the gantry and a short arc cannot
    // tell x from y) and superior-inferior; least squares of r r^T = P diag(a, a, c) P.
    const glm::dmat3 Exy(glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0.0)), Ez = glm::dmat3(1.0) - Exy;
    double N[2][2] = {{0, 0}, {0, 0}}, rhs[2] = {0, 0};
    for (std::size_t i = 0; i < rays_.size(); ++i) {
        if (!use[i]) continue;
        const glm::dmat3 P = perpendicular(rays_[i].d);
        const glm::dvec3 res = P * (rays_[i].a - mean);
        const glm::dmat3 B[2] = {P * Exy * P, P * Ez * P};
        for (int k = 0; k < 2; ++k) {
            rhs[k] += glm::dot(res, B[k] * res);
            for (int l = 0; l < 2; ++l) N[k][l] += frobenius(B[k], B[l]);
        }
    }
    const double det = N[0][0] * N[1][1] - N[0][1] * N[1][0];
    if (!(std::abs(det) > 1e-12)) return false;
    const double lat = (N[1][1] * rhs[0] - N[0][1] * rhs[1]) / det, si = (N[0][0] * rhs[1] - N[1][0] * rhs[0]) / det;
    mean_ = mean;
    var_ = glm::max(glm::dvec3(lat, lat, si), glm::dvec3(0.0));
    return true;
}

}  // namespace lt
