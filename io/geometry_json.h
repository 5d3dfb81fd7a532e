// geometry.json: the native acquisition description (DESIGN.md). Strict: unknown keys,
// missing fields, non-finite numbers and zero projections are InputErrors.
#pragma once
#include <string>

#include "core/geometry.h"

namespace lt {

CbctGeometry read_geometry_json(const std::string& path);
// Atomic write; projection file names are written as stored (relative).
void write_geometry_json(const std::string& path, const CbctGeometry& g);

}  // namespace lt
