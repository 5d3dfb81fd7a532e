#include "core/geometry.h"

#include <cmath>

#include "core/volume.h"

namespace lt {

bool GridGeometry::same_grid(const GridGeometry& o, double tol_mm) const {
    if (size != o.size) return false;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(origin_mm[a] - o.origin_mm[a]) > tol_mm) return false;
        if (std::abs(spacing_mm[a] - o.spacing_mm[a]) > tol_mm) return false;
        for (int b = 0; b < 3; ++b)
            if (std::abs(direction[a][b] - o.direction[a][b]) > 1e-6) return false;
    }
    return true;
}

ViewGeometry ViewGeometry::make(const CbctGeometry& g, double angle_deg, glm::dvec2 offset_mm) {
    const double th = angle_deg * M_PI / 180.0;
    const glm::dvec3 toward_source(std::sin(th), -std::cos(th), 0.0);
    ViewGeometry v;
    v.sad_mm = g.sad_mm;
    v.sid_mm = g.sid_mm;
    v.source_mm = g.isocenter_mm + g.sad_mm * toward_source;
    v.u_axis = glm::dvec3(std::cos(th), std::sin(th), 0.0);
    v.v_axis = glm::dvec3(0.0, 0.0, -1.0);
    v.detector_centre_mm = g.isocenter_mm - (g.sid_mm - g.sad_mm) * toward_source + offset_mm.x * v.u_axis +
                           offset_mm.y * v.v_axis;
    v.pixel_u_mm = g.detector.pixel_u_mm;
    v.pixel_v_mm = g.detector.pixel_v_mm;
    v.cols = g.detector.cols;
    v.rows = g.detector.rows;
    return v;
}

ViewGeometry ViewGeometry::make(const CbctGeometry& g, std::size_t i) {
    const ProjectionEntry& p = g.projections.at(i);
    return make(g, p.angle_deg, p.offset_mm);
}

glm::dvec3 ViewGeometry::pixel_to_world(double c, double r) const {
    return detector_centre_mm + (c - 0.5 * (cols - 1)) * pixel_u_mm * u_axis + (r - 0.5 * (rows - 1)) * pixel_v_mm * v_axis;
}

glm::dvec3 ViewGeometry::central_axis() const { return glm::normalize(glm::cross(u_axis, v_axis)); }

bool ViewGeometry::project(const glm::dvec3& world_mm, glm::dvec2& out_cr) const {
    // The detector plane is perpendicular to the central axis n (û × v̂ points from source to detector).
    const glm::dvec3 n = central_axis();
    const glm::dvec3 d = world_mm - source_mm;
    const double along = glm::dot(d, n);
    if (!(along > 1e-9)) return false;
    const double t = glm::dot(detector_centre_mm - source_mm, n) / along;
    const glm::dvec3 hit = source_mm + t * d;
    const glm::dvec3 rel = hit - detector_centre_mm;
    out_cr.x = glm::dot(rel, u_axis) / pixel_u_mm + 0.5 * (cols - 1);
    out_cr.y = glm::dot(rel, v_axis) / pixel_v_mm + 0.5 * (rows - 1);
    return true;
}

Ray ViewGeometry::ray_through(double c, double r) const {
    return Ray{source_mm, glm::normalize(pixel_to_world(c, r) - source_mm)};
}

}  // namespace lt
