// lungtrack: the only place that turns errors into exit statuses.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "app/commands.h"
#include "core/errors.h"
#include "core/printable.h"

namespace {

const char* kUsage =
    "usage: lungtrack <command> [options]\n"
    "  synth  --out DIR [--preset small|clinical] [--variant NAME] [--seed N] ...\n"
    "  drr    --ct CT --geometry G --out DIR [--tumor MASK --mode full|tumor-free|tumor-only]\n"
    "         [--method exact|trilinear] [--step-vox S] [--roi x,y,w,h] [--backend cpu|gl]\n"
    "  track  --ct CT --tumor MASK --geometry G --out DIR [--groundtruth GT.csv]\n"
    "         [--backend cpu|gl] [--window-scale K] [--search-radius-px R] [--report]\n"
    "  view   [same inputs as track] [--results DIR]\n"
    "  report --results DIR --geometry G --out DIR [--groundtruth GT.csv]\n"
    "  bench  [--out DIR] [--quick] [--repeats N] [--preset small|clinical] [--variant V] [--no-gl] [--no-peers]\n"
    "  convert --ct DICOM_DIR [--series UID] [--rtstruct RS.dcm --structure NAME] --out DIR\n"
    "  convert --projections SCAN_DIR --out DIR\n"
    "  demo\n"
    "Inputs: --ct takes a MetaImage or a folder of DICOM CT files (--series UID picks one of several);\n"
    "  --tumor takes a label MetaImage or an RTSTRUCT with --structure NAME.\n";

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::fputs(kUsage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    const std::string cmd = argv[1];
    lt::CommandArgs args(argv + 2, argv + argc);
    try {
        if (cmd == "synth") return lt::cmd_synth(args);
        if (cmd == "drr") return lt::cmd_drr(args);
        if (cmd == "track") return lt::cmd_track(args);
        if (cmd == "view") return lt::cmd_view(args);
        if (cmd == "report") return lt::cmd_report(args);
        if (cmd == "bench") return lt::cmd_bench(args);
        if (cmd == "demo") return lt::cmd_demo(args);
        if (cmd == "convert") return lt::cmd_convert(args);
        std::fprintf(stderr, "lungtrack: unknown command '%s'\n%s", lt::printable(cmd, 60).c_str(), kUsage);
        return 2;
    } catch (const lt::InputError& e) {
        std::fprintf(stderr, "lungtrack %s: error: %s\n", lt::printable(cmd).c_str(), e.what());
        return 2;
    } catch (const lt::UsageError& e) {  // may quote what the user typed: escaped too
        std::fprintf(stderr, "lungtrack %s: error: %s\n", lt::printable(cmd).c_str(), lt::printable(e.what()).c_str());
        return 2;
    } catch (const lt::GlError& e) {
        std::fprintf(stderr, "lungtrack %s: GL error: %s\n", cmd.c_str(), e.what());
        return 3;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "lungtrack %s: error: out of memory\n", cmd.c_str());
        return 3;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lungtrack %s: internal error: %s\n", cmd.c_str(), e.what());
        return 1;
    }
}
