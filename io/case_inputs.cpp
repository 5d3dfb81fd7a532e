#include "io/case_inputs.h"

#include <algorithm>
#include <filesystem>

#include "core/errors.h"
#include "core/printable.h"
#include "io/dicom_ct.h"
#include "io/dicom_dataset.h"
#include "io/elekta_xvi.h"
#include "io/geometry_json.h"
#include "io/metaimage.h"
#include "io/rtk_geometry.h"
#include "io/rtstruct.h"
#include "io/varian_scan.h"

namespace lt {

std::string case_title(const CaseInfo& info) {
    // Text from the files: escaped (core/printable.h) and cut to DICOM's 64-character LO.
    const std::string id = printable(info.patient_id, 64), desc = printable(info.series_description, 64);
    if (id.empty()) return desc;
    if (desc.empty()) return id;
    return id + " - " + desc;
}

VolumeF read_ct_input(const std::string& path, const std::string& series, CaseInfo* info) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        DicomCtSeries s = read_dicom_ct(path, series);
        if (info) *info = CaseInfo{s.patient_id, s.series_description, s.frame_of_reference_uid};
        return std::move(s.hu);
    }
    if (dicom::has_dicom_magic(path))
        throw InputError(path, "a single DICOM file: give --ct the folder holding the CT series");
    if (!series.empty()) throw InputError(path, "--series applies to a folder of DICOM files");
    if (info) *info = CaseInfo{};
    return read_ct_hu(path);
}

VolumeU8 read_tumor_input(const std::string& path, const std::string& structure, const VolumeF& ct,
                          const CaseInfo& ct_info) {
    if (dicom::has_dicom_magic(path)) {
        if (structure.empty()) {
            throw InputError(path, "an RTSTRUCT: name the tumour with --structure NAME (structures: " +
                                       quoted_list(rtstruct_structure_names(path)) + ")");
        }
        if (ct_info.frame_of_reference_uid.empty())
            throw InputError(path, "an RTSTRUCT needs the DICOM CT series it was drawn on as --ct (a MetaImage CT has "
                                   "no frame of reference to check it against)");
        return read_rtstruct_mask(path, structure, ct.grid, ct_info.frame_of_reference_uid);
    }
    if (!structure.empty()) throw InputError(path, "--structure applies to an RTSTRUCT file");
    VolumeU8 label = read_label(path, ct.grid);
    if (std::none_of(label.voxels.begin(), label.voxels.end(), [](std::uint8_t v) { return v != 0; }))
        throw InputError(path, "the tumour label has no non-zero voxel");
    return label;
}

CbctGeometry read_geometry_input(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        if (is_xvi_scan_folder(path)) return read_xvi_scan(path);
        if (is_varian_scan_folder(path)) return read_varian_scan(path);
        if (fs::is_regular_file(fs::path(path) / "geometry.json", ec))  // a converted (or synthetic) case
            return read_geometry_json((fs::path(path) / "geometry.json").string());
        throw InputError(path, "a folder that is neither an Elekta XVI scan (_Frames.xml + .his), a Varian scan "
                               "(Scan.xml + .xim/.hnd) nor holds a geometry.json");
    }
    const fs::path p(path);
    const std::string dir = p.parent_path().empty() ? "." : p.parent_path().string();
    if (p.filename() == "_Frames.xml") return read_xvi_scan(dir);
    if (p.filename() == "Scan.xml") return read_varian_scan(dir);
    if (is_rtk_geometry_file(path)) return read_rtk_geometry(path, rtk_projection_files_beside(path));
    return read_geometry_json(path);
}

}  // namespace lt
