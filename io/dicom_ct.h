// The planning CT from a folder of DICOM CT image files (one slice per file), through DCMTK.
//
// Read: every regular file of the folder (not its subfolders; names starting with '.' are
// skipped) must be a DICOM Part 10 file. CT Image Storage files are grouped by
// SeriesInstanceUID; other SOP classes (an RTSTRUCT beside the series, a DICOMDIR...) and CT
// localizers (ImageType LOCALIZER: the scout) are skipped. A folder with several CT series needs `series_uid` (the error lists each series'
// UID, description and slice count).
//  - Slices are ordered by ImagePositionPatient projected on the slice normal
//    (row direction x column direction of ImageOrientationPatient), never by file name or
//    InstanceNumber. The volume's grid: i along the row direction (columns), j along the
//    column direction (rows), k along the normal; origin = the first slice's
//    ImagePositionPatient; spacing = PixelSpacing (column spacing, row spacing) and the mean
//    slice gap. HFS, FFS, HFP, FFP (and any orthonormal orientation) are carried by the
//    direction matrix: voxel positions are DICOM LPS patient coordinates as written.
//  - HU = RescaleSlope x stored value + RescaleIntercept, per slice (both required).
//  - Refused, with the reason: gantry tilt (GantryDetectorTilt != 0, or slice positions
//    that do not stack along the normal), uneven slice spacing, missing slices (a gap that is
//    a multiple of the spacing), two slices at one position, slices that differ in size,
//    pixel spacing, orientation or frame of reference, a single slice, multi-frame images,
//    compressed pixel data that does not decode (RLE, JPEG, JPEG-LS are decoded), colour, BitsAllocated other than 8/16, PixelData whose length is not
//    Rows x Columns x BitsAllocated/8, a missing required tag, a volume over the memory cap
//    (checked before anything is allocated).
#pragma once
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/volume.h"

namespace lt {

struct DicomCtSeries {
    VolumeF hu;
    std::string patient_id;
    std::string series_uid;
    std::string series_description;
    std::string frame_of_reference_uid;  // RTSTRUCTs drawn on this CT must name it
};

// Throws InputError naming the folder (choice of series, nothing found) or the file.
DicomCtSeries read_dicom_ct(const std::string& dir, const std::string& series_uid = "",
                            std::size_t memory_cap_bytes = kDefaultMemoryCapBytes);

}  // namespace lt
