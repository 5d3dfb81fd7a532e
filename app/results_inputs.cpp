#include "app/results_inputs.h"

#include <filesystem>
#include <fstream>

#include "app/system_info.h"
#include "core/errors.h"
#include "core/parallel.h"
#include "core/sha256.h"
#include "tracking/intensify.h"

namespace lt {

namespace fs = std::filesystem;

nlohmann::json describe_inputs(const std::vector<std::pair<std::string, std::string>>& named_paths) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [name, path] : named_paths) {
        if (path.empty()) continue;
        std::error_code ec;
        const fs::path abs = fs::absolute(path, ec);
        j[name] = {{"path", (ec ? fs::path(path) : abs.lexically_normal()).string()}, {"sha256", sha256_of_path(path)}};
    }
    return j;
}

nlohmann::json read_summary_json(const std::string& results_dir) {
    const std::string path = (fs::path(results_dir) / "summary.json").string();
    if (!fs::exists(path)) return nlohmann::json::object();
    nlohmann::json j;
    try {
        std::ifstream in(path);
        j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
        throw InputError(path, "not valid JSON");
    }
    if (!j.is_object()) throw InputError(path, "not a JSON object");
    return j;
}

std::optional<std::string> remembered_input(const Args& args, const std::string& name, const nlohmann::json& summary,
                                            const std::string& results_dir, bool required,
                                            std::vector<std::string>& warnings, bool* as_recorded) {
    if (as_recorded) *as_recorded = false;
    const std::string summary_path = (fs::path(results_dir) / "summary.json").string();
    std::string recorded_path, recorded_hash;
    if (summary.contains("inputs") && summary["inputs"].is_object() && summary["inputs"].contains(name)) {
        const auto& e = summary["inputs"][name];
        if (!e.is_object() || !e.contains("path") || !e["path"].is_string())
            throw InputError(summary_path, "inputs." + name + " has no path");
        recorded_path = e["path"].get<std::string>();
        if (e.contains("sha256") && e["sha256"].is_string()) recorded_hash = e["sha256"].get<std::string>();
    }
    std::string path;
    if (args.has(name)) {
        path = args.str(name);
    } else if (!recorded_path.empty()) {
        if (!fs::exists(recorded_path)) {
            if (required)
                throw InputError(summary_path, "records --" + name + " " + recorded_path + ", which no longer exists (give --" + name + ")");
            warnings.push_back("--" + name + " " + recorded_path + " recorded in " + summary_path + " no longer exists; left out");
            return std::nullopt;
        }
        path = recorded_path;
    } else {
        if (required)
            throw UsageError("missing required option --" + name + " (" + summary_path + " does not record it)");
        return std::nullopt;
    }
    if (!recorded_hash.empty() && fs::exists(path)) {
        const std::string now = sha256_of_path(path);
        if (as_recorded) *as_recorded = now == recorded_hash;
        if (now != recorded_hash)
            warnings.push_back("--" + name + " " + path + " has SHA-256 " + now.substr(0, 12) + "..., the results were made from " +
                               recorded_hash.substr(0, 12) + "... (" + recorded_path + ")");
    }
    return path;
}

nlohmann::json tracker_settings(const TrackerOptions& o) {
    return {{"window_scale", o.window_scale},
            {"search_radius_px", o.search_radius_px},
            {"box_margin_px", o.box_margin_px},
            {"motion_margin_mm", o.motion_margin_mm},
            {"placement_steps", o.placement_steps},
            {"placement_binning", o.placement_binning},
            {"full_search_mm", o.full_search_mm},
            {"recover_below_cc", o.recover_below_cc},
            {"ambiguity_margin", o.ambiguity_margin},
            {"weak_second_cc", o.weak_second_cc},
            {"prediction_history", o.prediction_history},
            {"intensification", to_string(o.intensification)},
            {"refine_alignment", o.refine_alignment},
            {"passes", o.passes},
            {"local_fit", o.local_fit},
            {"local_anatomy", o.local_anatomy},
            {"follow_tumor", o.follow_tumor},
            {"breathing_reference", o.breathing_reference},
            {"breathing_choose", o.breathing_choose}};
}

std::string cpu_description() {
    return "CPU: " + cpu_model() + ", " + std::to_string(hardware_threads()) + " hardware threads";
}

std::string command_line(const std::string& command, const CommandArgs& args) {
    auto quote = [](const std::string& s) {
        const bool plain = !s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=:,+@%") ==
                                             std::string::npos;
        if (plain) return s;
        std::string q = "'";
        for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
        return q + "'";
    };
    std::string line = "lungtrack " + command;
    for (const std::string& a : args) line += " " + quote(a);
    return line;
}

}  // namespace lt
