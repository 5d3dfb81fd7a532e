// `lungtrack synth`: the dynamic thorax phantom imaged by a simulated CBCT acquisition.
// Writes ct.mha (int16 HU), tumor.mha (uint8), projections/proj_NNNN.exr (float32 line
// integrals), geometry.json and groundtruth.csv.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "core/geometry.h"
#include "sim/breathing.h"
#include "sim/detector_physics.h"
#include "sim/phantom_thorax.h"

namespace lt::sim {

struct SynthConfig {
    std::string preset = "clinical";
    std::string variant = "none";
    std::uint64_t seed = 1;
    // CT grid, centred laterally on the patient and along z on the isocentre.
    std::array<int, 3> ct_size{512, 512, 200};
    glm::dvec3 ct_spacing_mm{0.9, 0.9, 1.6};
    // Acquisition.
    double sad_mm = 1000.0, sid_mm = 1536.0;
    DetectorSpec detector{512, 512, 0.8, 0.8};
    int projections = 660;
    double start_deg = 0.0, arc_deg = 360.0, duration_s = 120.0;
    glm::dvec2 detector_offset_mm{0.0};
    std::optional<glm::dvec3> isocenter_mm;  // default: the tumour centre (as planned)
    // Speed: the static anatomy is projected from a coarser copy on a binned detector.
    int project_downsample_xy = 2, project_downsample_z = 1, detector_binning = 2;
    double step_vox = 1.0;
    // Content.
    PhantomParams phantom;
    BreathingParams breathing;
    std::string trace_csv;  // non-empty: the motion comes from this file
    bool motion = true;
    EnergyModel energy;
    DetectorParams physics;
    bool preview = false;  // also write preview PNGs of projection 0 and the DRR there
};

// "small" or "clinical"; UsageError otherwise.
SynthConfig preset_config(const std::string& preset);
// "none", "fast-breathing", "small-tumor-low-dose", "near-spine"; UsageError otherwise.
void apply_variant(SynthConfig& c, const std::string& variant);

struct SynthReport {
    double phantom_s = 0.0, projections_s = 0.0, total_s = 0.0;
    glm::dvec3 isocenter_mm{0.0};
    glm::dvec3 tumor_centroid_mm{0.0};
    double tumor_volume_mm3 = 0.0;
};

// Progress: (done, total) after each projection; may be called from worker threads
// (calls are serialised).
using ProgressFn = std::function<void(int done, int total)>;

// Gantry angle and time of projection i.
double projection_angle_deg(const SynthConfig& c, int i);
double projection_time_s(const SynthConfig& c, int i);

// The projected tumour: line integral (mu·mm, the tumour's mu minus the lung it displaces)
// of the tumour displaced by `shift_mm`, added into `img` over the pixels it covers
// (3×3 rays per pixel). Returns the intensity-weighted centroid (c, r); false if it
// falls off the detector.
bool add_tumor_projection(const Tumor& t, const glm::dvec3& shift_mm, double delta_mu_per_mm,
                          const ViewGeometry& view, ImageF& img, glm::dvec2& centroid_cr);

SynthReport run_synth(const SynthConfig& c, const std::string& out_dir, const ProgressFn& progress = {});

}  // namespace lt::sim
