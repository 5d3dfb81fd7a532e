// Helpers shared by the tests: scratch folders and running the lungtrack binary.
#pragma once
#include <string>

namespace lt::test {

// A fresh, empty folder under the build tree for this test (removed and re-created).
std::string scratch_dir(const std::string& name);

struct RunResult {
    int exit_status = -1;
    std::string output;  // stdout and stderr together
};
// Runs `lungtrack <args>` (args are passed to /bin/sh: quote what needs it).
RunResult run_lungtrack(const std::string& args);

}  // namespace lt::test
