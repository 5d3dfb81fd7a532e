// A DICOM CT slice (DCMTK underneath), read as the fourth slice of a small series beside three
// valid ones (fuzz/companions/dicom_ct/): the series reader's checks across slices run too.
#include <filesystem>

#include "fuzz_support.h"
#include "io/dicom_ct.h"

LT_FUZZ_READER({
    const std::string dir = lt::fuzz::companion_dir("dicom_ct");
    const std::string slice = lt::fuzz::write_input(data, size, ".dcm");
    std::filesystem::copy_file(slice, std::filesystem::path(dir) / "IM3",
                               std::filesystem::copy_options::overwrite_existing);
    lt::read_dicom_ct(dir, "", lt::fuzz::kFuzzMemoryCapBytes);
})
