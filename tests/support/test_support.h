// Helpers shared by the tests: scratch folders and running the lungtrack binary.
#pragma once
#include <string>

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

// A w x h test image: smooth structure plus seeded Gaussian noise, offset + amplitude · s.
ImageF textured(int w, int h, double offset, double amplitude, unsigned seed);

}  // namespace lt::test
