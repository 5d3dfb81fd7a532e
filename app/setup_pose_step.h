// `--register-pose auto|on|off` of the commands that build the tracker's scene: the patient's
// rigid setup error registered from the projections (tracking/pose_registration.h) and applied
// to the CT and label grids before the scene is made, so every DRR, the planned tumour
// position, the tracker's corridor and its 3D model use the posed plan.
#pragma once
#include <cstddef>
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

// Reads --register-pose (default auto), registers on the first `projections` of `geometry`
// unless off, moves ct's and label's grids by the pose found (never the voxels) and prints one
// line. Returns the summary.json block "setup_pose". `on` makes a registration that cannot run
// (fewer than 4 readable projections) a UsageError; `auto` then keeps the plan.
nlohmann::json register_and_apply_setup_pose(const Args& a, const CbctGeometry& geometry, std::size_t projections,
                                             VolumeF& ct, VolumeU8& label);

// The block of summary.json for one registration (and the mode that asked for it).
nlohmann::json setup_pose_json(const PoseRegistration& r, RegisterPose mode);

}  // namespace lt
