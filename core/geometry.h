// CBCT acquisition geometry: the contract of DESIGN.md "Coordinates and geometry".
//   source   = iso + SAD·(sin θ, −cos θ, 0)
//   detector = iso − (SID − SAD)·(sin θ, −cos θ, 0) + offset_u·û + offset_v·v̂
//   û = (cos θ, sin θ, 0), v̂ = (0, 0, −1)
//   pixel (c, r) centre = detector + (c − (cols−1)/2)·pu·û + (r − (rows−1)/2)·pv·v̂
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace lt {

struct DetectorSpec {
    int cols = 512;
    int rows = 512;
    double pixel_u_mm = 0.8;  // along û (columns)
    double pixel_v_mm = 0.8;  // along v̂ (rows)
};

enum class ProjectionValues { LineIntegral, Intensity };

// How a projection file becomes line integrals. Image: an image file read by its extension and
// converted by the geometry's `values`. The others are a vendor's raw frames, each converted by
// its own rule (io/vendor_frames.h, docs/formats.md); geometry.json never holds them (`convert`
// writes them out as EXR line integrals).
enum class ProjectionFormat { Image, ElektaHis, VarianHnd, VarianXim };

struct ProjectionEntry {
    std::string file;          // as written in geometry.json (relative to it)
    int index_in_file = -1;    // slice of a 3D stack (or frame of a multi-frame .his); -1: a 2D image
    double angle_deg = 0.0;    // IEC 61217 gantry angle
    double time_s = 0.0;
    glm::dvec2 offset_mm{0.0}; // detector shift along û, v̂
    ProjectionFormat format = ProjectionFormat::Image;
    bool flip_rows = false;    // the file's first row is the inferior edge (RTK's and the vendors' frames)
    std::string air_file;      // Varian: the air (flood) frame, relative to base_dir; empty: air_counts
    double air_scale = 1.0;    // Varian: I0 = air pixel · air_scale (frame's / air's norm chamber)
    double air_counts = 0.0;   // Varian without an air frame: the uniform I0 in counts
};

struct CbctGeometry {
    double sad_mm = 1000.0;
    double sid_mm = 1536.0;
    DetectorSpec detector;
    glm::dvec3 isocenter_mm{0.0};
    ProjectionValues values = ProjectionValues::LineIntegral;
    double i0 = 0.0;                       // required when values == Intensity
    std::vector<ProjectionEntry> projections;
    std::string base_dir;                  // folder of geometry.json; files are relative to it

    // Scale from detector distances to distances at the isocentre.
    double iso_scale() const { return sad_mm / sid_mm; }
};

struct Ray {
    glm::dvec3 origin_mm;
    glm::dvec3 dir;  // unit
};

// The geometry of one projection, derived from CbctGeometry.
struct ViewGeometry {
    glm::dvec3 source_mm{0.0};
    glm::dvec3 detector_centre_mm{0.0};  // centre of the pixel grid (offset included)
    glm::dvec3 u_axis{1, 0, 0};
    glm::dvec3 v_axis{0, 0, -1};
    double pixel_u_mm = 1.0, pixel_v_mm = 1.0;
    int cols = 0, rows = 0;
    double sad_mm = 1000.0, sid_mm = 1536.0;

    static ViewGeometry make(const CbctGeometry& g, double angle_deg, glm::dvec2 offset_mm = glm::dvec2(0.0));
    static ViewGeometry make(const CbctGeometry& g, std::size_t projection_index);

    // World point of the centre of pixel (c, r); c, r may be fractional.
    glm::dvec3 pixel_to_world(double c, double r) const;
    // Continuous pixel coordinates (c, r) where the ray source->world_mm hits the detector.
    // Returns false (and leaves out untouched) when the point is not in front of the source.
    bool project(const glm::dvec3& world_mm, glm::dvec2& out_cr) const;
    Ray ray_through(double c, double r) const;
    glm::dvec3 central_axis() const;  // unit vector source -> detector centre (no offset)
};

}  // namespace lt
