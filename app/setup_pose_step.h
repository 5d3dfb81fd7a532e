// `--register-pose auto|on|off` of the commands that build the tracker's scene: the patient's
// rigid setup error registered from the projections (tracking/pose_registration.h) and applied
// to the CT and label grids before the scene is made, so every DRR, the planned tumour
// position, the tracker's corridor and its 3D model use the posed plan.
#pragma once
#include <cstddef>
#include <future>
#include <string>

#include <nlohmann/json.hpp>

#include "app/args.h"
#include "core/geometry.h"
#include "core/volume.h"
#include "tracking/pose_registration.h"

namespace lt {

enum class RegisterPose { Auto, On, Off };
// "auto", "on", "off"; UsageError otherwise.
RegisterPose parse_register_pose(const std::string& s);
std::string to_string(RegisterPose m);

// --register-pose (default auto).
RegisterPose register_pose_mode(const Args& a);

// The registration on a thread of its own, on the first `projections` of `geometry` (ct, label
// and geometry must outlive it and stay unchanged until it is done): `track` tracks meanwhile
// (app/track_pipeline.h).
std::future<PoseRegistration> start_setup_registration(const CbctGeometry& geometry, std::size_t projections,
                                                       const VolumeF& ct, const VolumeU8& label);

// `on` makes a registration that could not run (fewer than 4 readable projections) a UsageError.
void check_setup_pose(const PoseRegistration& r, RegisterPose mode);

// Prints the console's `setup pose:` line; returns the summary.json block "setup_pose".
nlohmann::json report_setup_pose(const PoseRegistration& r, RegisterPose mode);

// Reads --register-pose (default auto), registers on the first `projections` of `geometry`
// unless off, moves ct's and label's grids by the pose found (never the voxels) and prints one
// line. Returns the summary.json block "setup_pose". `on` makes a registration that cannot run
// (fewer than 4 readable projections) a UsageError; `auto` then keeps the plan.
nlohmann::json register_and_apply_setup_pose(const Args& a, const CbctGeometry& geometry, std::size_t projections,
                                             VolumeF& ct, VolumeU8& label);

// `view --results DIR` with the CT and tumour the results remember: the pose they were tracked
// with (DIR/summary.json "setup_pose", at `summary_path`) when `same_inputs` (CT, tumour and
// geometry are the files the results were made from) and --register-pose is not given, so the
// view neither registers again nor disagrees with the results; otherwise as
// register_and_apply_setup_pose, with a one-line warning on stderr when the inputs differ.
// InputError naming summary.json for a malformed block.
nlohmann::json results_or_registered_setup_pose(const Args& a, const CbctGeometry& geometry, VolumeF& ct,
                                                VolumeU8& label, const nlohmann::json& summary,
                                                const std::string& summary_path, bool same_inputs);

// summary.json's "setup_pose" block back as a registration (pose, applied, frames). InputError
// naming `path` for a block that is not one (missing or non-finite numbers, unknown mode).
PoseRegistration setup_pose_from_json(const nlohmann::json& block, const std::string& path);

// The block of summary.json for one registration (and the mode that asked for it).
nlohmann::json setup_pose_json(const PoseRegistration& r, RegisterPose mode);

}  // namespace lt
