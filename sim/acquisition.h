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
#include "sim/anatomy_motion.h"
#include "sim/breathing.h"
#include "sim/detector_physics.h"
#include "sim/phantom_thorax.h"
#include "sim/planning_scan.h"
#include "sim/setup_error.h"

namespace lt::sim {

// How the patient on the couch differs from the planning CT (issue #12); all off by default,
// which leaves the series byte-identical to the ones before these existed.
struct PatientChanges {
    bool ct_rescan = false;             // the planning CT is another scan (planning_scan.h)
    PlanningScanParams scan;
    bool setup_error = false;           // the patient lies off the plan (setup_error.h)
    std::optional<glm::dvec3> setup_shift_mm, setup_rotation_deg;  // both unset: random from the seed;
                                                                   // one set: the other is zero
    double max_setup_shift_mm = 5.0, max_setup_rotation_deg = 2.0;
    bool anatomy_motion = false;        // breathing moves the anatomy, the heart beats
    AnatomyMotionParams anatomy;
    bool tumor_change = false;          // the tumour has grown or shrunk, slightly reshaped
    std::optional<double> tumor_volume_factor;  // unset: random, 5-15 % up or down
    double tumor_reshape = 0.06;
    bool any() const { return ct_rescan || setup_error || anatomy_motion || tumor_change; }
};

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
    PatientChanges changes;
    bool preview = false;  // also write preview PNGs of projection 0 and the DRR there
};

// "small" or "clinical"; UsageError otherwise.
SynthConfig preset_config(const std::string& preset);
// "none", "fast-breathing", "small-tumor-low-dose", "near-spine", "realistic" (every patient
// change on); UsageError otherwise.
void apply_variant(SynthConfig& c, const std::string& variant);

struct SynthReport {
    double phantom_s = 0.0, projections_s = 0.0, total_s = 0.0;
    glm::dvec3 isocenter_mm{0.0};
    glm::dvec3 tumor_centroid_mm{0.0};
    double tumor_volume_mm3 = 0.0;
    // With patient changes (else as planned / zero).
    glm::dvec3 true_tumor_centroid_mm{0.0};
    double true_tumor_volume_mm3 = 0.0;
    SetupError setup;
    int phase_volumes = 0;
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
