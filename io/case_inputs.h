// The inputs of a case as the user names them on the command line: the planning CT, the
// tumour and the acquisition. One place decides what a path is, so every command (track,
// view, drr, bench, convert) accepts the same things:
//   CT        a MetaImage file (HU), or a folder of DICOM CT files (io/dicom_ct.h)
//   tumour    a label MetaImage on the CT grid, or an RTSTRUCT file with a structure name
//             (io/rtstruct.h; the CT must then be the DICOM series it was drawn on)
//   geometry  geometry.json; an RTK geometry XML (with the MetaImage projections beside it);
//             a vendor scan folder (Elekta XVI: _Frames.xml + .his; Varian: Scan.xml + .xim/.hnd)
//             or its _Frames.xml / Scan.xml; a folder holding geometry.json
// Every problem is an InputError naming the file.
#pragma once
#include <string>

#include "core/geometry.h"
#include "core/volume.h"

namespace lt {

// What a window title or a report may show of the case: no more patient data than this
// (and the frame of reference, which an RTSTRUCT must share with its CT).
struct CaseInfo {
    std::string patient_id;              // empty when the input does not carry one
    std::string series_description;      // of the CT series
    std::string frame_of_reference_uid;  // of a DICOM CT; empty for a MetaImage
};

// "PATIENT_ID - SERIES DESCRIPTION" (the parts present, escaped for printing), "" when neither is.
std::string case_title(const CaseInfo& info);

// CT in HU. `series` picks one series of a folder holding several (empty: the only one).
VolumeF read_ct_input(const std::string& path, const std::string& series = "", CaseInfo* info = nullptr);

// Tumour label on the CT's grid (non-zero = tumour). `structure` names the structure of an
// RTSTRUCT (required for one; empty for a label image); `ct_info` is what read_ct_input
// returned for `ct` (an RTSTRUCT's frame of reference must be the CT's). An empty label is an
// InputError.
VolumeU8 read_tumor_input(const std::string& path, const std::string& structure, const VolumeF& ct,
                          const CaseInfo& ct_info = {});

// The acquisition (projections, angles, detector).
CbctGeometry read_geometry_input(const std::string& path);

}  // namespace lt
