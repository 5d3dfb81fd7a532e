#include "app/convert.h"

#include "app/geometry_args.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "app/args.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/memory_budget.h"
#include "io/case_inputs.h"
#include "io/geometry_json.h"
#include "io/projection_io.h"

namespace lt {

namespace fs = std::filesystem;

int convert_projections(const std::string& scan_path, const std::string& out_dir, bool quiet,
                        std::optional<glm::dvec3> isocenter_mm) {
    const CbctGeometry in = read_geometry_input(scan_path);
    const std::size_t frame_bytes = std::size_t(in.detector.cols) * std::size_t(in.detector.rows) * sizeof(float);
    if (frame_bytes * in.projections.size() > memory_budget_bytes())
        throw InputError(scan_path, std::to_string(in.projections.size()) + " frames of " + std::to_string(in.detector.cols) +
                                        "x" + std::to_string(in.detector.rows) + " are over the memory cap");
    // Convert every frame before writing anything: a bad frame leaves no partial output.
    std::vector<ImageF> frames;
    frames.reserve(in.projections.size());
    std::size_t clamped = 0;
    for (std::size_t i = 0; i < in.projections.size(); ++i) {
        ProjectionLoadInfo info;
        frames.push_back(load_projection(in, i, &info));
        clamped += info.clamped_pixels;
    }

    CbctGeometry out = in;
    out.base_dir = out_dir;
    out.values = ProjectionValues::LineIntegral;
    out.i0 = 0.0;
    if (isocenter_mm) out.isocenter_mm = *isocenter_mm;
    create_output_folder((fs::path(out_dir) / "projections").string());
    for (std::size_t i = 0; i < frames.size(); ++i) {
        char name[64];
        std::snprintf(name, sizeof name, "projections/proj_%04zu.exr", i);
        ProjectionEntry& e = out.projections[i];
        e.file = name;
        e.index_in_file = -1;
        e.format = ProjectionFormat::Image;
        e.flip_rows = false;
        e.air_file.clear();
        e.air_scale = 1.0;
        e.air_counts = 0.0;
        write_exr((fs::path(out_dir) / name).string(), frames[i]);
    }
    write_geometry_json((fs::path(out_dir) / "geometry.json").string(), out);
    if (!quiet)
        std::printf("convert: %zu projections (%dx%d) from %s -> %s/geometry.json%s\n", frames.size(), in.detector.cols,
                    in.detector.rows, scan_path.c_str(), out_dir.c_str(),
                    clamped ? (" (" + std::to_string(clamped) + " dark pixels clamped)").c_str() : "");
    return 0;
}

int convert_projections(const CommandArgs& args) {
    const Args a(args, {"projections", "out", "isocenter-mm"}, {"quiet"});
    const std::string scan = a.str("projections"), out = a.str("out");
    if (scan.empty()) throw UsageError("option --projections: empty path");
    if (out.empty()) throw UsageError("option --out: empty folder name");
    return convert_projections(scan, out, a.flag("quiet"), parse_isocenter(a));
}

}  // namespace lt
