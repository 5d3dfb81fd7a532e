// lungtrack: the only place that turns errors into exit statuses.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <stdlib.h>

#include "app/commands.h"
#include "app/exit_status.h"
#include "app/help.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/memory_budget.h"
#include "core/printable.h"

namespace {

std::string usage() {
    return "usage: lungtrack <command> [options]   (lungtrack help COMMAND for one)\n" + lt::command_list() +
           "any command: --memory-budget-gb G   the most one input may make us allocate (default: half of\n"
           "             the machine's memory; also LT_MEMORY_BUDGET_GB)\n"
           "exit status:\n" +
           lt::exit_status_table();
}

// Takes --memory-budget-gb G (or =G) out of the arguments, wherever it is, and hands it to the
// readers through LT_MEMORY_BUDGET_GB (core/memory_budget.h): one budget for the whole run.
void take_memory_budget_option(std::vector<std::string>& args) {
    const std::string opt = "--memory-budget-gb";
    for (std::size_t i = 0; i < args.size();) {
        std::string value;
        if (args[i] == opt) {
            if (i + 1 >= args.size()) throw lt::UsageError("option " + opt + " needs a value");
            value = args[i + 1];
            args.erase(args.begin() + std::ptrdiff_t(i), args.begin() + std::ptrdiff_t(i) + 2);
        } else if (args[i].rfind(opt + "=", 0) == 0) {
            value = args[i].substr(opt.size() + 1);
            args.erase(args.begin() + std::ptrdiff_t(i));
        } else {
            ++i;
            continue;
        }
        lt::parse_memory_budget_gb(value, "option " + opt);
        ::setenv(lt::kMemoryBudgetEnv, value.c_str(), 1);
    }
    lt::memory_budget_bytes();  // a malformed LT_MEMORY_BUDGET_GB is refused before any work
}

// `lungtrack help [COMMAND]`, `lungtrack help --man [FILE]`.
int help(int argc, char** argv) {
    if (argc < 3) {
        std::fputs(usage().c_str(), stdout);
        return 0;
    }
    const std::string what = argv[2];
    if (what == "--man") {  // to stdout, or into the file named next (the build installs it)
        if (argc > 3) lt::write_text_atomically(argv[3], lt::man_page());
        else std::fputs(lt::man_page().c_str(), stdout);
        return 0;
    }
    const std::string text = lt::command_help(what);
    if (text.empty()) {
        std::fprintf(stderr, "lungtrack help: unknown command '%s'\n%s", lt::printable(what, 60).c_str(), usage().c_str());
        return 2;
    }
    std::fputs(text.c_str(), stdout);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::fputs(usage().c_str(), argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (!std::strcmp(argv[1], "--version")) {
        std::printf("lungtrack %s\n", LT_VERSION);
        return 0;
    }
    std::vector<std::string> all(argv + 1, argv + argc);
    std::string cmd = all[0];
    try {
        take_memory_budget_option(all);
        if (all.empty()) throw lt::UsageError("no command");
        cmd = all[0];
        const lt::CommandArgs args(all.begin() + 1, all.end());
        if (cmd == "help") return help(argc, argv);
        if (cmd == "synth") return lt::cmd_synth(args);
        if (cmd == "drr") return lt::cmd_drr(args);
        if (cmd == "track") return lt::cmd_track(args);
        if (cmd == "replay") return lt::cmd_replay(args);
        if (cmd == "view") return lt::cmd_view(args);
        if (cmd == "report") return lt::cmd_report(args);
        if (cmd == "bench") return lt::cmd_bench(args);
        if (cmd == "demo") return lt::cmd_demo(args);
        if (cmd == "convert") return lt::cmd_convert(args);
        std::fprintf(stderr, "lungtrack: unknown command '%s'\n%s", lt::printable(cmd, 60).c_str(), usage().c_str());
        return 2;
    } catch (...) {
        return int(lt::report_current_exception(cmd, stderr));
    }
}
