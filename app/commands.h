// The lungtrack subcommands. Each returns the process exit status and throws
// InputError / UsageError for bad input (main maps those to status 2).
#pragma once
#include <string>
#include <vector>

namespace lt {

using CommandArgs = std::vector<std::string>;  // arguments after the subcommand name

int cmd_synth(const CommandArgs& args);
int cmd_drr(const CommandArgs& args);
int cmd_track(const CommandArgs& args);
int cmd_replay(const CommandArgs& args);
int cmd_view(const CommandArgs& args);
int cmd_report(const CommandArgs& args);
int cmd_bench(const CommandArgs& args);
int cmd_demo(const CommandArgs& args);
int cmd_convert(const CommandArgs& args);

}  // namespace lt
