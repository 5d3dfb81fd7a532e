// Vendor raw frames (Elekta .his, Varian .hnd/.xim) to line integrals, for load_projection.
//   Elekta XVI .his: μL = ln(65536 / (65536 − s)) for a stored value s (0 and 65535, the dead
//     and saturated codes, read as 1), the rule of RTK's Elekta reader (XVI stores the
//     flood-corrected intensity inverted: s = 65536·(1 − I/I0)).
//   Varian .hnd/.xim: μL = ln(I0 / I) with I0 = air frame · (frame's norm chamber / air's),
//     or a uniform I0 when the scan carries no air frame.
// Ratios I/I0 below kMinIntensityFraction are clamped like load_projection's intensities.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"

namespace lt {

// Regular files in `dir` whose extension is `ext` (lower case, with the dot; compared
// case-insensitively), sorted by path. `recursive` descends into sub-folders except those named
// `skip_dir` (case-insensitive).
std::vector<std::string> list_files_with_extension(const std::string& dir, const std::string& ext, bool recursive,
                                                   const std::string& skip_dir = "");

// The frame of entry `e` (file at `path`) as line integrals, rows as stored (no flip).
// `clamped` counts the clamped pixels. InputError names the file.
ImageF vendor_frame_line_integrals(const CbctGeometry& g, const ProjectionEntry& e, const std::string& path,
                                   std::size_t& clamped);

// Elekta's rule above, for one stored value.
double xvi_line_integral(unsigned stored);

}  // namespace lt
