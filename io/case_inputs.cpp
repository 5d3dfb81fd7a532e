#include "io/case_inputs.h"

#include <algorithm>

#include "core/errors.h"
#include "io/geometry_json.h"
#include "io/metaimage.h"

namespace lt {

VolumeF read_ct_input(const std::string& path, const std::string& series, CaseInfo* info) {
    if (!series.empty()) throw InputError(path, "--series applies to a folder of DICOM files");
    if (info) *info = CaseInfo{};
    return read_ct_hu(path);
}

VolumeU8 read_tumor_input(const std::string& path, const std::string& structure, const VolumeF& ct) {
    if (!structure.empty()) throw InputError(path, "--structure applies to an RTSTRUCT file");
    VolumeU8 label = read_label(path, ct.grid);
    if (std::none_of(label.voxels.begin(), label.voxels.end(), [](std::uint8_t v) { return v != 0; }))
        throw InputError(path, "the tumour label has no non-zero voxel");
    return label;
}

CbctGeometry read_geometry_input(const std::string& path) { return read_geometry_json(path); }

}  // namespace lt
