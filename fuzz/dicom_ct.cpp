// A DICOM CT slice (DCMTK underneath), read as the fourth slice of a small series beside three
// valid ones (fuzz/companions/dicom_ct/): the series reader's checks across slices run too.
#include "fuzz_support.h"
#include "io/dicom_ct.h"

LT_FUZZ_READER({
    const std::string dir = lt::fuzz::write_into_companions("dicom_ct", "IM3", data, size);
    lt::read_dicom_ct(dir, "", lt::fuzz::kFuzzMemoryCapBytes);
})
