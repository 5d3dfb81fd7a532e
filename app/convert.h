// `lungtrack convert --projections SCAN --out DIR`: a vendor scan (Elekta XVI folder, Varian
// folder, an RTK geometry XML with its images — anything read_geometry_input reads) written as
// the native set: DIR/geometry.json and DIR/projections/proj_NNNN.exr (float32 line integrals,
// our orientation), so a converted case can be shared without the clinic's files.
#pragma once
#include <string>

namespace lt {

// Reads everything first (every frame is converted before anything is written), then writes the
// EXR files and geometry.json last, each atomically. Returns 0; bad input throws InputError
// (exit status 2 in main), nothing written then. Prints one summary line unless `quiet`.
int convert_projections(const std::string& scan_path, const std::string& out_dir, bool quiet);

}  // namespace lt
