// The tumour from a DICOM RT Structure Set (RTSTRUCT), rasterised onto the CT's grid.
//
// Read: the structure named `structure` (StructureSetROISequence ROIName, matched
// case-insensitively, padding ignored) and its CLOSED_PLANAR contours (ROIContourSequence
// item with that ReferencedROINumber). Each contour must lie in one slice plane of the CT:
// every point within max(0.01 mm, 1% of the slice spacing) of the same slice (else refused,
// naming the contour and the distance). On each slice the contours are filled together by the
// even-odd rule at the voxel centres: several contours on a slice are several islands, a
// contour inside another is a hole. A slice without a contour stays empty, even between two
// slices that have one (no interpolation).
// Refused: not an RTSTRUCT, a missing structure (the error lists the names), two structures
// of that name, a FrameOfReferenceUID that is not the CT's (both named), a contour with fewer
// than 3 points or a ContourData count that is not 3 x NumberOfContourPoints, non-finite
// coordinates, a contour on no slice of the CT, a structure with no CLOSED_PLANAR contour or
// covering no voxel.
#pragma once
#include <string>
#include <vector>

#include "core/volume.h"

namespace lt {

// The ROINames of the file, in its order.
std::vector<std::string> rtstruct_structure_names(const std::string& path);

// The structure as a label on `ct_grid` (1 inside, 0 outside). `ct_frame_of_reference_uid`
// is the CT series' FrameOfReferenceUID; the structure's must equal it.
VolumeU8 read_rtstruct_mask(const std::string& path, const std::string& structure, const GridGeometry& ct_grid,
                            const std::string& ct_frame_of_reference_uid);

}  // namespace lt
