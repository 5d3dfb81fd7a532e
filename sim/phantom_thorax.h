// The digital thorax: analytic anatomy (HU, DICOM LPS mm) voxelised into a CT grid, and a
// lobulated tumour (a union of spheres) whose geometry is kept analytically so that its
// projections and ground truth are exact. Deterministic from the seed.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/volume.h"
#include "sim/phantom_shapes.h"

namespace lt::sim {

struct PhantomParams {
    std::uint64_t seed = 1;
    std::string tumor_lobe = "rll";              // rul, rml, rll, lul, lll, near-spine
    std::optional<glm::dvec3> tumor_centre_mm;   // overrides the lobe's position
    double tumor_diameter_mm = 25.0;
    double tumor_hu = 30.0;
    double ct_noise_hu = 8.0;                    // CT image noise (sigma)
    bool keep_true_ct = false;                   // also return the noise-free planning anatomy
};

// Nominal tumour centre of a lobe; UsageError for an unknown name.
glm::dvec3 lobe_centre_mm(const std::string& lobe);

struct TumorSphere {
    glm::dvec3 centre_mm{0.0};
    double radius_mm = 0.0;
};

// The tumour at its reference (planning, end-exhale) position.
struct Tumor {
    std::vector<TumorSphere> spheres;
    double hu = 30.0;
    glm::dvec3 centroid_mm{0.0};  // volume centroid of the union
    double volume_mm3 = 0.0;
    Box3 bounds;

    bool inside(const glm::dvec3& p_mm) const;
    // Length (mm) of the segment from + t·dir, t in [0, t_max], inside the union (dir unit).
    double chord_mm(const glm::dvec3& from_mm, const glm::dvec3& dir, double t_max) const;
};

// Lobulated tumour: a central sphere and a few lobes reaching about diameter/2.
Tumor make_tumor(const glm::dvec3& centre_mm, double diameter_mm, double hu, std::uint64_t seed);

// The tumour as it has changed since the planning CT: each lobe's radius and distance from
// the centroid perturbed by a relative sigma `reshape`, then scaled about the planned
// centroid to volume_factor times the planned volume. Deterministic from the seed.
Tumor changed_tumor(const Tumor& planned, double volume_factor, double reshape, std::uint64_t seed);

struct Phantom {
    VolumeF static_hu;  // anatomy without the tumour (lung where the tumour would be)
    VolumeF ct_hu;      // planning CT: tumour at the reference position, integer HU
    VolumeU8 label;     // 1 where the tumour covers at least half a voxel
    VolumeF true_ct_hu; // with keep_true_ct: ct_hu before its noise and rounding
    Tumor tumor;
    double lung_hu_at_tumor = -850.0;  // mean static HU over the tumour: what it displaces
};

// The anatomy painted into `grid` (identity direction required). Throws UsageError when
// the tumour does not lie in lung.
Phantom build_phantom(const PhantomParams& p, const GridGeometry& grid);

}  // namespace lt::sim
