// The results remember their inputs: `track` records in summary.json which files it read
// (absolute path and SHA-256) and its settings, so `report --results DIR` and
// `view --results DIR` need no --geometry, --ct or --tumor. An input named again on the
// command line wins; a file whose digest differs from the recorded one gets a warning line.
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/args.h"
#include "app/commands.h"
#include "tracking/tracker.h"

namespace lt {

// {"ct": {"path": "/abs/ct.mha", "sha256": "…"}, …} for the given (name, path) pairs; empty
// paths are left out.
nlohmann::json describe_inputs(const std::vector<std::pair<std::string, std::string>>& named_paths);

// DIR/summary.json as JSON (an empty object when the file is absent); InputError when it is
// not a JSON object.
nlohmann::json read_summary_json(const std::string& results_dir);

// The path of input `name` (also the option's name: ct, tumor, geometry, groundtruth): the
// option when given, else the one recorded in the summary (nullopt when neither). A recorded
// path that no longer exists is an InputError naming summary.json when `required`, else left
// out with a warning. A digest differing from the recorded one appends a warning to `warnings`.
// `as_recorded` (when given): whether the file is the one the results were made from (its
// digest equals the recorded one; false when none was recorded or it was left out).
std::optional<std::string> remembered_input(const Args& args, const std::string& name, const nlohmann::json& summary,
                                            const std::string& results_dir, bool required,
                                            std::vector<std::string>& warnings, bool* as_recorded = nullptr);

// Every TrackerOptions field, by its name in the code (summary.json "settings").
nlohmann::json tracker_settings(const TrackerOptions& o);

// "CPU: <model>, N hardware threads" (from /proc/cpuinfo): the device of the CPU backend.
std::string cpu_description();

// "lungtrack track --ct 'a b.mha' …": the command as a shell would take it back.
std::string command_line(const std::string& command, const CommandArgs& args);

}  // namespace lt
