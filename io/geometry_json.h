// geometry.json: the native acquisition description (DESIGN.md). Strict: unknown keys,
// missing fields, non-finite numbers and zero projections are InputErrors.
//
// Choices beyond DESIGN.md's example:
//  - "format" must be "lungtrack-geometry" and "version" the integer 1.
//  - Required: format, version, sad_mm, sid_mm, detector {cols, rows, pixel_mm [u, v]},
//    isocenter_mm [x, y, z], values, projections (at least one). Per projection: file
//    (non-empty string) and angle_deg.
//  - Optional per projection: time_s (default 0), index_in_file (integer >= 0; absent = a 2D
//    file), offset_mm [du, dv] (default 0, 0).
//  - sad_mm, sid_mm, pixel sizes finite and > 0; sid_mm > sad_mm; cols, rows integers in
//    1..16384 (512.0 is not an integer here).
//  - "values": "line_integral" or "intensity"; "intensity" needs "i0" > 0, and "i0" with
//    "line_integral" is an error (it would be silently meaningless).
//  - Numbers beyond double range (1e999) and duplicate keys are errors; strings where
//    numbers belong are errors (no conversions).
//  - base_dir is the folder of the json file ("." for a bare file name).
#pragma once
#include <string>

#include "core/geometry.h"

namespace lt {

CbctGeometry read_geometry_json(const std::string& path);
// Atomic write; projection file names are written as stored (relative). Entries that are vendor
// or RTK frames (format other than Image, or flip_rows) throw std::invalid_argument. time_s is always
// written; index_in_file only when >= 0; offset_mm only when non-zero. Numbers are written
// with round-trip precision. Non-finite numbers throw std::invalid_argument.
void write_geometry_json(const std::string& path, const CbctGeometry& g);

}  // namespace lt
