// What `lungtrack track` writes for the 3D motion (issue #13), checked on a finished track of
// the small preset run with --groundtruth (called from track_cli_test.cpp's end-to-end test,
// so the phantom is synthesised and tracked once).
#pragma once
#include <string>

namespace lt::test {

void check_motion3d_outputs(const std::string& out_dir);

}  // namespace lt::test
