// Rigid 2D/3D registration of the planning CT to the projections (issue #12): the patient's
// setup error (3 shifts, 3 rotations about the isocentre) estimated before tracking, so every
// DRR the tracker renders comes from the patient's true pose. A rotation moves near and far
// anatomy oppositely in a projection, which no 2D shift of the tracker's first search undoes.
//
// Method: a few projections spread over the acquisition, binned (2x2 means) to a coarse and a
// fine level, against DRRs of a block-mean copy of the CT rendered through the posed grid
// (renderer/drr_cpu.h, exact). Similarity: normalised correlation of the image gradients
// (insensitive to the projection's offset, gain and smooth scatter), outside the tumour's
// planned projection plus a margin (the tumour moves and changed). Gauss-Newton with central
// finite differences, Levenberg damping, step doubling and Cauchy weights (edges that breathe
// count less), coarse to fine, from identity. The pose is kept only if it lowers the cost at
// the fine level and is a plausible setup error. docs/benchmarks.md "Setup registration".
#pragma once
#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"
#include "core/rigid_pose.h"
#include "core/volume.h"

namespace lt {

struct PoseRegistrationOptions {
    int frames = 12;                 // projections used, spread over the series by index
    int fine_detector_px = 64;       // the fine level's detector at most this many pixels across
                                     // (2x2 means, powers of two); the coarse level half of it
    double voxel_mm = 3.6;           // CT voxel (block means) both levels' DRRs are rendered from
    double tumor_margin_mm = 12.0;   // around the label's box, left out of the similarity
    int iterations_per_level = 6;
    int max_extrapolations = 3;      // after a good step, up to this many more of it (doubling)
    double robust_scale = 2.0;       // Cauchy weights at this many robust sigmas of the residual (0: none)
    // Beyond these the optimum is not a setup error (the similarity was fooled): identity kept.
    double max_shift_mm = 25.0, max_rotation_deg = 6.0;
    int threads = 0;                 // DRR threads (0: all cores)
};

struct PoseRegistration {
    RigidPose pose;                  // the estimate (identity when none was kept)
    bool applied = false;            // pose is not identity because the registration improved the cost
    double cost_identity = 0.0;      // 1 - mean gradient correlation at the fine level, before
    double cost_final = 0.0;         // ... and at `pose`
    std::vector<std::size_t> frames; // projection indices used
    int evaluations = 0;             // DRR sets rendered (one DRR per frame each)
    double time_s = 0.0;             // wall clock
    double cpu_s = 0.0;              // CPU time: its thread's with threads 1, else the process's meanwhile
    double load_s = 0.0;             // of time_s: reading the frames
    double prepare_s = 0.0;          // ... the block-mean CT and the two levels' targets
    std::array<int, 2> level_evaluations{0, 0};  // DRR sets per level (coarse, fine)
    std::string note;                // why the identity was kept, when it was
};

// `load(i)` returns projection i as line integrals (as io/projection_io.h load_projection); a
// frame whose load throws InputError is skipped (another index of its stretch is tried).
// `hu`: the planning CT (HU); `label`: the tumour on its grid. Fewer than 4 usable frames keep
// the identity (note says so). Throws UsageError for a label off the CT's grid.
using ProjectionLoader = std::function<ImageF(std::size_t index)>;
PoseRegistration register_setup_pose(const VolumeF& hu, const VolumeU8& label, const CbctGeometry& geometry,
                                     std::size_t projections, const ProjectionLoader& load,
                                     const PoseRegistrationOptions& opts = {});

// Moves the CT's and the label's grids by `pose` (origin, direction; the voxels stay): what
// track and view do with an applied registration before they make the scene.
void apply_setup_pose(const RigidPose& pose, VolumeF& ct, VolumeU8& label);

// The similarity alone (for tests and tools): 1 - mean gradient correlation at the fine level
// for `pose`, on the same frames and masks register_setup_pose uses.
double setup_pose_cost(const VolumeF& hu, const VolumeU8& label, const CbctGeometry& geometry,
                       std::size_t projections, const ProjectionLoader& load, const RigidPose& pose,
                       const PoseRegistrationOptions& opts = {});

}  // namespace lt
