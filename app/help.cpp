#include "app/help.h"

#include <utility>
#include <vector>

#include "app/exit_status.h"

namespace lt {
namespace {

struct Entry {
    const char* name;
    const char* synopsis;  // as in the README block (continuation lines indented)
    const char* details;
};

const std::vector<Entry>& entries() {
    static const std::vector<Entry> e = {
        {"synth",
         "lungtrack synth  --out DIR [--preset small|clinical] [--variant fast-breathing|small-tumor-low-dose|near-spine|realistic] ...\n"
         "                 [--ct-rescan] [--setup-error] [--anatomy-motion] [--tumor-change]\n",
         "Simulates a CBCT scan of the digital dynamic thorax phantom: DIR/ct.mha, tumor.mha, geometry.json,\n"
         "projections and groundtruth.csv. Motion, tumour and dose options: --seed, --tumor-diameter-mm,\n"
         "--amplitude-si-mm, --period-s, --photons, --projections, --arc-deg, --start-deg, --no-noise, --no-motion.\n"
         "The patient differs from the plan with --ct-rescan (the planning CT is another scan), --setup-error\n"
         "(random; or exactly --setup-shift-mm X,Y,Z and/or --setup-rotation-deg RX,RY,RZ, the part not given\n"
         "zero), --anatomy-motion (breathing anatomy, heart beat) and --tumor-change (or --tumor-volume-change\n"
         "PCT); --variant realistic turns all on.\n"},
        {"drr",
         "lungtrack drr    --ct CT --geometry G --out DIR [--tumor MASK --mode full|tumor-free|tumor-only]\n"
         "                 [--method exact|trilinear|slices] [--step-vox S] [--roi x,y,w,h] [--backend cpu|gl|auto]\n",
         "Digitally reconstructed radiographs of the CT at the geometry's angles (line integrals).\n"},
        {"track",
         "lungtrack track  --ct CT --tumor MASK --geometry G --out DIR [--groundtruth GT.csv]\n"
         "                 [--backend cpu|gl|auto] [--window-scale K] [--search-radius-px R] [--report] [--quiet]\n"
         "                 [--breathing-reference on|off] [--follow [--timeout-s S]]\n",
         "Tracks the tumour through every projection (two-stage NCC). Writes DIR/track.csv and DIR/summary.json\n"
         "(which remembers the inputs with their SHA-256 and the settings); --report adds the QA report\n"
         "DIR/report/report.pdf. A progress bar on a terminal, plain lines in a log, none with --quiet.\n"
         "The patient's setup error (3 shifts, 3 rotations about the isocentre) is registered on 12 projections\n"
         "and the CT posed by it (--register-pose auto|on|off; summary.json \"setup_pose\"; not with --follow),\n"
         "beside the first frames: they are tracked again when a pose is kept, as if it had been known at once.\n"
         "--breathing-reference on (the default): the tumour-free reference's soft anatomy follows the breathing\n"
         "the projection shows around the tumour, its bone kept still; off: the static planning CT's, faster.\n"
         "--follow tracks the frames as the scan writes them (the geometry lists the planned frames; a frame\n"
         "still being written is waited for; one the scanner dropped or wrote unreadable is skipped 2 s after a\n"
         "later frame's file appears, listed in summary.json \"follow\" \"skipped_frames\"), appends each row to\n"
         "DIR/track.live.csv as it is found, records the latency from a file's completion to its row\n"
         "(summary.json \"latency_ms\"), and ends when every planned frame is tracked or skipped, or after S\n"
         "seconds (default 30) without a new one.\n"
         "--backend: cpu (the default, the reference), gl (fails when no GL 4.5 context can be made), or auto\n"
         "(gl where it can run, else cpu with a one-line notice); the same for drr and demo.\n"},
        {"replay",
         "lungtrack replay --from SERIES_DIR --to DIR [--fps F] [--quiet]\n",
         "Writes a recorded series into DIR as a scanner would: geometry.json first, then each frame at its\n"
         "time_s (or F frames per second), by a temporary name and a rename. For track --follow and view --follow.\n"},
        {"view",
         "lungtrack view   [--results DIR] [same inputs as track] [--backend auto|gl|cpu] [--script F] [--screenshot P]\n",
         "The QA workstation window over DIR: scrub the angles, mark misses (M) with notes. The inputs the\n"
         "results remember are used unless given again (a changed file is reported as a warning). With --ct and\n"
         "--tumor it tracks as it shows; --follow [--timeout-s S] tracks and shows each frame as the scan writes it.\n"
         "The tracker computes in the window's GL context (auto, the default; a CPU thread with a notice where\n"
         "it cannot; --backend gl: fail instead) or on a CPU thread (--backend cpu).\n"},
        {"report",
         "lungtrack report --results DIR --out DIR [--geometry G] [--groundtruth GT.csv] [--quiet]\n",
         "The QA report of tracked results with the physicist's marks: OUT/report.pdf (cover with inputs and\n"
         "their SHA-256, success rate, positions against time and angle, CCs, errors, contact sheet of the\n"
         "misses, 3D motion), the same plots as PNG, marks.csv. Inputs are those the results remember.\n"},
        {"convert",
         "lungtrack convert --ct DICOM_DIR [--series UID] [--rtstruct RS.dcm --structure NAME] --out DIR\n"
         "lungtrack convert --projections SCAN_DIR --out DIR\n",
         "Writes the native set from the clinic's files: ct.mha (HU) and tumor.mha from a DICOM CT series and an\n"
         "RTSTRUCT; geometry.json with EXR line integrals from an Elekta XVI or Varian scan folder or an RTK XML\n"
         "(--isocenter-mm X,Y,Z places the isocentre in the CT; a scan folder does not say where it is).\n"},
        {"bench",
         "lungtrack bench  [--out DIR] [--quick] [--realtime] [--quiet]\n",
         "The paper's Table I on this machine, with the peers and the speed/accuracy trade.\n"},
        {"demo",
         "lungtrack demo   [--preset small|clinical] [--out DIR] [--backend cpu|gl|auto]\n",
         "Simulates the phantom scan, tracks it, scores it and writes the QA report; prints the command\n"
         "that opens the results in the workstation.\n"},
        {"help", "lungtrack help   [COMMAND]   |   lungtrack --version\n", "This text; the version.\n"},
    };
    return e;
}

std::string troff_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '\\') o += "\\e";
        else if (c == '-') o += "\\-";
        else o += c;
    }
    return o;
}

}  // namespace

const std::string& command_list() {
    static const std::string list = [] {
        std::string s;
        for (const Entry& e : entries()) s += e.synopsis;
        return s;
    }();
    return list;
}

std::string command_help(const std::string& command) {
    for (const Entry& e : entries())
        if (command == e.name) return std::string(e.synopsis) + "\n" + e.details;
    return {};
}

std::string man_page() {
    std::string m = ".TH LUNGTRACK 1 \"\" \"lungtrack " LT_VERSION "\" \"User Commands\"\n"
                    ".SH NAME\nlungtrack \\- lung tumour tracking QA on CBCT projections\n.SH SYNOPSIS\n.nf\n";
    m += troff_escape(command_list());
    m += ".fi\n.SH COMMANDS\n";
    for (const Entry& e : entries()) {
        m += ".TP\n.B " + std::string(e.name) + "\n";
        for (char c : troff_escape(e.details)) m += c == '\n' ? ' ' : c;
        m += "\n";
    }
    m += ".SH OPTIONS\n.TP\n.B \\-\\-memory\\-budget\\-gb G\nAny command: the most one input may make lungtrack allocate, in GiB "
         "(default: half of the machine's memory). Larger volumes, stacks or images are refused before anything is allocated.\n";
    m += ".SH ENVIRONMENT\n.TP\n.B LT_MEMORY_BUDGET_GB\nThe memory budget, as \\-\\-memory\\-budget\\-gb.\n"
         ".TP\n.B LT_GL_DISABLE\nSet to 1: no GL context is created, as on a machine without OpenGL 4.5 (tests).\n";
    m += ".SH EXIT STATUS\n";
    for (const ExitStatusRow& r : exit_status_rows())
        m += ".TP\n.B " + std::to_string(int(r.status)) + "\n" + troff_escape(r.meaning) + "\n";
    return m;
}

}  // namespace lt
