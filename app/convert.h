// `lungtrack convert`: clinical inputs to the native set (DESIGN.md), so a case can be shared
// without the clinic's files. app/cmd_convert.cpp owns the subcommand and the CT/tumour path
// (--ct DICOM_DIR [--series UID] [--rtstruct RS.dcm --structure NAME] --out DIR: ct.mha,
// tumor.mha); the projection path (--projections SCAN_DIR --out DIR: geometry.json and its
// projections) is convert_projections, in app/convert_projections.cpp.
#pragma once
#include "app/commands.h"

namespace lt {

// The whole `convert` argument list when it names --projections (it parses its own options,
// --out included). Returns the exit status; InputError / UsageError for bad input.
int convert_projections(const CommandArgs& args);

}  // namespace lt
