#include "app/setup_pose_step.h"

#include <cmath>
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
    j["load_s"] = r.load_s;
    j["prepare_s"] = r.prepare_s;
    j["drr_sets_per_level"] = r.level_evaluations;
    if (!r.note.empty()) j["note"] = r.note;
    return j;
}

RegisterPose register_pose_mode(const Args& a) { return parse_register_pose(a.str_or("register-pose", "auto")); }

std::future<PoseRegistration> start_setup_registration(const CbctGeometry& geometry, std::size_t projections,
                                                       const VolumeF& ct, const VolumeU8& label) {
    return std::async(std::launch::async, [&geometry, projections, &ct, &label] {
        PoseRegistrationOptions o;
        o.threads = 1;  // one core; the tracker has the other (same DRRs whatever the thread count)
        return register_setup_pose(ct, label, geometry, projections,
                                   [&](std::size_t i) { return load_projection(geometry, i); }, o);
    });
}

void check_setup_pose(const PoseRegistration& r, RegisterPose mode) {
    if (mode == RegisterPose::On && r.frames.size() < 4)
        throw UsageError("--register-pose on: " + r.note + " (" + std::to_string(r.frames.size()) + " read)");
}

nlohmann::json report_setup_pose(const PoseRegistration& r, RegisterPose mode) {
    check_setup_pose(r, mode);
    const glm::dvec3 s = r.pose.shift_mm, d = r.pose.rotation_deg;
    std::printf("setup pose: shift (%.2f, %.2f, %.2f) mm, rotation (%.2f, %.2f, %.2f) deg, cost %.4f -> %.4f, "
                "%zu projections, %.1f s (CPU %.1f s)%s%s\n",
                s.x, s.y, s.z, d.x, d.y, d.z, r.cost_identity, r.cost_final, r.frames.size(), r.time_s, r.cpu_s,
                r.applied ? "" : ": plan kept, ", r.note.c_str());
    return setup_pose_json(r, mode);
}

nlohmann::json register_and_apply_setup_pose(const Args& a, const CbctGeometry& geometry, std::size_t projections,
                                             VolumeF& ct, VolumeU8& label) {
    const RegisterPose mode = register_pose_mode(a);
    if (mode == RegisterPose::Off) return setup_pose_json(PoseRegistration{}, mode);
    const PoseRegistration r = register_setup_pose(
        ct, label, geometry, projections, [&](std::size_t i) { return load_projection(geometry, i); });
    check_setup_pose(r, mode);
    if (r.applied) apply_setup_pose(r.pose, ct, label);
    return report_setup_pose(r, mode);
}

PoseRegistration setup_pose_from_json(const nlohmann::json& block, const std::string& path) {
    const auto bad = [&](const std::string& what) { return InputError(path, "setup_pose: " + what); };
    if (!block.is_object()) throw bad("not an object");
    if (!block.contains("applied") || !block["applied"].is_boolean()) throw bad("no \"applied\" true or false");
    const auto v3 = [&](const char* key) {
        if (!block.contains(key) || !block[key].is_array() || block[key].size() != 3) throw bad(std::string(key) + ": not 3 numbers");
        glm::dvec3 v;
        for (int a = 0; a < 3; ++a) {
            const auto& e = block[key][a];
            if (!e.is_number() || !std::isfinite(e.get<double>())) throw bad(std::string(key) + ": not 3 finite numbers");
            v[a] = e.get<double>();
        }
        return v;
    };
    PoseRegistration r;
    r.applied = block["applied"].get<bool>();
    if (!r.applied) return r;
    r.pose.shift_mm = v3("shift_mm");
    r.pose.rotation_deg = v3("rotation_deg");
    r.pose.isocenter_mm = v3("isocenter_mm");
    return r;
}

nlohmann::json results_or_registered_setup_pose(const Args& a, const CbctGeometry& geometry, VolumeF& ct,
                                                VolumeU8& label, const nlohmann::json& summary,
                                                const std::string& summary_path, bool same_inputs) {
    const bool recorded = summary.is_object() && summary.contains("setup_pose");
    if (!recorded || a.has("register-pose")) return register_and_apply_setup_pose(a, geometry, geometry.projections.size(), ct, label);
    const nlohmann::json& block = summary["setup_pose"];
    const PoseRegistration r = setup_pose_from_json(block, summary_path);
    // The recorded pose is about the isocentre the results used; another one (--isocenter-mm) is another plan.
    const bool same_iso = !r.applied || glm::length(r.pose.isocenter_mm - geometry.isocenter_mm) < 1e-6;
    if (!same_inputs || !same_iso) {
        std::fprintf(stderr, "lungtrack view: warning: %s: its setup pose is for other inputs%s; registered again\n",
                     summary_path.c_str(), same_iso ? "" : " (another isocentre)");
        return register_and_apply_setup_pose(a, geometry, geometry.projections.size(), ct, label);
    }
    if (r.applied) apply_setup_pose(r.pose, ct, label);
    const glm::dvec3 s = r.pose.shift_mm, d = r.pose.rotation_deg;
    std::printf("setup pose: as the results (%s): %s shift (%.2f, %.2f, %.2f) mm, rotation (%.2f, %.2f, %.2f) deg\n",
                summary_path.c_str(), r.applied ? "applied," : "plan kept,", s.x, s.y, s.z, d.x, d.y, d.z);
    return block;
}

}  // namespace lt
