#include "app/setup_pose_step.h"

#include <cstdio>

#include "core/errors.h"
#include "io/projection_io.h"

namespace lt {

RegisterPose parse_register_pose(const std::string& s) {
    if (s == "auto") return RegisterPose::Auto;
    if (s == "on") return RegisterPose::On;
    if (s == "off") return RegisterPose::Off;
    throw UsageError("option --register-pose: '" + s + "' (expected auto, on or off)");
}

std::string to_string(RegisterPose m) {
    return m == RegisterPose::Auto ? "auto" : m == RegisterPose::On ? "on" : "off";
}

nlohmann::json setup_pose_json(const PoseRegistration& r, RegisterPose mode) {
    const auto v3 = [](const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
    nlohmann::json j = {{"mode", to_string(mode)}, {"applied", r.applied}};
    if (mode == RegisterPose::Off) return j;
    j["shift_mm"] = v3(r.pose.shift_mm);
    j["rotation_deg"] = v3(r.pose.rotation_deg);
    j["isocenter_mm"] = v3(r.pose.isocenter_mm);
    j["convention"] = "room = iso + Rz*Ry*Rx*(planned - iso) + shift (as truth.json's setup_error)";
    j["cost_before"] = r.cost_identity;
    j["cost_after"] = r.cost_final;
    j["frames_used"] = r.frames.size();
    j["frames"] = r.frames;
    j["drr_sets"] = r.evaluations;
    j["time_s"] = r.time_s;
    j["cpu_s"] = r.cpu_s;
    if (!r.note.empty()) j["note"] = r.note;
    return j;
}

nlohmann::json register_and_apply_setup_pose(const Args& a, const CbctGeometry& geometry, std::size_t projections,
                                             VolumeF& ct, VolumeU8& label) {
    const RegisterPose mode = parse_register_pose(a.str_or("register-pose", "auto"));
    if (mode == RegisterPose::Off) return setup_pose_json(PoseRegistration{}, mode);
    const PoseRegistration r = register_setup_pose(
        ct, label, geometry, projections, [&](std::size_t i) { return load_projection(geometry, i); });
    if (mode == RegisterPose::On && r.frames.size() < 4)
        throw UsageError("--register-pose on: " + r.note + " (" + std::to_string(r.frames.size()) + " read)");
    if (r.applied) apply_setup_pose(r.pose, ct, label);
    const glm::dvec3 s = r.pose.shift_mm, d = r.pose.rotation_deg;
    std::printf("setup pose: shift (%.2f, %.2f, %.2f) mm, rotation (%.2f, %.2f, %.2f) deg, cost %.4f -> %.4f, "
                "%zu projections, %.1f s (CPU %.1f s)%s%s\n",
                s.x, s.y, s.z, d.x, d.y, d.z, r.cost_identity, r.cost_final, r.frames.size(), r.time_s, r.cpu_s,
                r.applied ? "" : ": plan kept, ", r.note.c_str());
    return setup_pose_json(r, mode);
}

}  // namespace lt
