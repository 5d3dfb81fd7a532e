// `lungtrack convert --projections SCAN --out DIR [--isocenter-mm x,y,z] [--quiet]`: a vendor
// scan (Elekta XVI folder, Varian folder, an RTK geometry XML with its images — anything
// read_geometry_input reads) written as the native set: DIR/geometry.json and
// DIR/projections/proj_NNNN.exr (float32 line integrals, our orientation), so a converted case can
// be shared without the clinic's files. app/cmd_convert.cpp owns the subcommand (and the CT and
// tumour path); it hands the argument list to convert_projections when it names --projections.
#pragma once
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "app/commands.h"

namespace lt {

// Reads everything first (every frame is converted before anything is written), then writes the
// EXR files and geometry.json last, each atomically. Returns 0; bad input throws InputError
// (exit status 2 in main), nothing written then. Prints one summary line unless `quiet`.
// A scan folder does not say where the isocentre is in the planning CT (the plan does):
// `isocenter_mm` sets it (CT coordinates, mm); without it geometry.json gets the scan's own
// (0, 0, 0, RTK's convention: the CT's origin is the isocentre).
int convert_projections(const std::string& scan_path, const std::string& out_dir, bool quiet,
                        std::optional<glm::dvec3> isocenter_mm = std::nullopt);

// The whole `convert` argument list (options --projections, --out, --isocenter-mm, flag --quiet);
// UsageError for anything else.
int convert_projections(const CommandArgs& args);

}  // namespace lt
