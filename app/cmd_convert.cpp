// `lungtrack convert`: a DICOM CT series (and a structure of its RTSTRUCT) to ct.mha
// (and tumor.mha); --projections goes to convert_projections (app/convert.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "app/args.h"
#include "app/commands.h"
#include "app/convert.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/metaimage.h"

namespace lt {

namespace {

bool names_projections(const CommandArgs& argv) {
    return std::any_of(argv.begin(), argv.end(),
                       [](const std::string& a) { return a == "--projections" || a.rfind("--projections=", 0) == 0; });
}

// int16 when every HU is an integer in its range (a rescale slope of 1, as CTs write), else float.
MetaElementType hu_storage(const VolumeF& ct) {
    const bool integral = std::all_of(ct.voxels.begin(), ct.voxels.end(), [](float v) {
        return v == std::nearbyint(v) && v >= float(std::numeric_limits<std::int16_t>::min()) &&
               v <= float(std::numeric_limits<std::int16_t>::max());
    });
    return integral ? MetaElementType::Short : MetaElementType::Float;
}

}  // namespace

int cmd_convert(const CommandArgs& argv) {
    // ---- the vendor projection formats: their own options and writer ----
    if (names_projections(argv)) {
        if (std::any_of(argv.begin(), argv.end(), [](const std::string& a) { return a.rfind("--ct", 0) == 0; }))
            throw UsageError("--ct and --projections are converted by separate runs (the same --out is fine)");
        return convert_projections(argv);
    }

    // ---- the CT series and its tumour ----
    const Args a(argv, {"ct", "series", "rtstruct", "structure", "out"}, {"quiet"});
    if (!a.has("ct")) throw UsageError("give --ct DICOM_DIR or --projections SCAN_DIR");
    const std::string ct_path = a.str("ct"), out = a.str("out");
    if (out.empty()) throw UsageError("option --out: empty folder name");
    if (a.has("rtstruct") != a.has("structure"))
        throw UsageError("--rtstruct RS.dcm and --structure NAME go together");

    // Everything is read and checked before anything is written.
    CaseInfo info;
    const VolumeF ct = read_ct_input(ct_path, a.str_or("series", ""), &info);
    VolumeU8 tumor;
    if (a.has("rtstruct")) tumor = read_tumor_input(a.str("rtstruct"), a.str("structure"), ct, info);

    create_output_folder(out);
    const std::string ct_out = out + "/ct.mha", tumor_out = out + "/tumor.mha";
    const MetaElementType stored = hu_storage(ct);
    write_metaimage(ct_out, ct, stored, true);
    if (!tumor.voxels.empty()) write_metaimage(tumor_out, tumor, true);

    if (!a.flag("quiet")) {
        const auto& s = ct.grid.size;
        std::printf("convert: %s: %d x %d x %d voxels of %.3g x %.3g x %.3g mm, %s%s\n", ct_out.c_str(), s[0], s[1], s[2],
                    ct.grid.spacing_mm.x, ct.grid.spacing_mm.y, ct.grid.spacing_mm.z,
                    stored == MetaElementType::Short ? "int16 HU" : "float HU",
                    case_title(info).empty() ? "" : (" (" + case_title(info) + ")").c_str());
        if (!tumor.voxels.empty()) {
            const auto n = std::count_if(tumor.voxels.begin(), tumor.voxels.end(), [](std::uint8_t v) { return v != 0; });
            std::printf("convert: %s: structure '%s', %ld voxels\n", tumor_out.c_str(), a.str("structure").c_str(), long(n));
        }
    }
    return 0;
}

}  // namespace lt
