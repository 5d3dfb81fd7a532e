// Helpers shared by the tests: scratch folders and running the lungtrack binary.
#pragma once
#include <string>

#include "core/geometry.h"
#include "core/image.h"

namespace lt::test {

// A fresh, empty folder under the build tree for this test (removed and re-created).
std::string scratch_dir(const std::string& name);

struct RunResult {
    int exit_status = -1;
    std::string output;  // stdout and stderr together
};
// Runs `lungtrack <args>` (args are passed to /bin/sh: quote what needs it).
RunResult run_lungtrack(const std::string& args);
// The same for commands that open a window: under the suite's X server (DISPLAY, set by
// scripts/run-tests' xvfb-run), or under a private Xvfb when started by hand without one.
RunResult run_lungtrack_windowed(const std::string& args);
// Any /bin/sh command line (a limit set with ulimit before the program, say); add 2>&1 for stderr.
RunResult run_shell(const std::string& cmd);

// A w x h test image: smooth structure plus seeded Gaussian noise, offset + amplitude · s.
ImageF textured(int w, int h, double offset, double amplitude, unsigned seed);

// A geometry over the slices of one MetaImage stack (`stack_file`, index_in_file k): n
// projections from 90° down in 10° steps, 0.2 s apart, SAD 1000 / SID 1500, cols x rows
// pixels of 1 mm.
CbctGeometry stack_geometry(int cols, int rows, int n, const std::string& stack_file);

// The DESIGN.md columns of track.csv, as its header line.
inline constexpr const char* kTrackCsvHeader =
    "index,angle_deg,u_px,v_px,cc_first,cc_second,status,first_x,first_y,first_w,first_h,second_x,second_y,"
    "second_w,second_h\n";

}  // namespace lt::test
