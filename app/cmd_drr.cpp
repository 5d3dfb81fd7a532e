// lungtrack drr: CPU reference DRRs of a CT for every projection of a geometry.json.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/args.h"
#include "app/backend_args.h"
#include "app/geometry_args.h"
#include "app/commands.h"
#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/geometry_json.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "renderer/attenuation.h"
#include "renderer/drr_cpu.h"
#include "renderer/gl_context.h"
#include "renderer/gl_drr.h"
#include "renderer/scene.h"

namespace lt {

namespace {

DrrMode parse_mode(const std::string& s) {
    if (s == "full") return DrrMode::Full;
    if (s == "tumor-free") return DrrMode::TumorFree;
    if (s == "tumor-only") return DrrMode::TumorOnly;
    throw UsageError("--mode: expected full, tumor-free or tumor-only, got '" + s + "'");
}

std::string numbered(const std::string& dir, std::size_t i, const char* ext) {
    char name[64];
    std::snprintf(name, sizeof name, "drr_%04zu.%s", i, ext);
    return (std::filesystem::path(dir) / name).string();
}

}  // namespace

int cmd_drr(const CommandArgs& argv) {
    const Args a(argv, {"ct", "series", "geometry", "out", "tumor", "structure", "mode", "method", "step-vox", "roi", "mu-water", "isocenter-mm",
                        "backend"});
    const BackendKind backend = resolve_backend(parse_backend(a, BackendAsk::Cpu), "drr");
    const std::string ct_path = a.str("ct"), geometry_path = a.str("geometry"), out_dir = a.str("out");
    const DrrMode mode = parse_mode(a.str_or("mode", "full"));
    DrrOptions opts;
    const bool use_gl = backend == BackendKind::Gl;
    // "slices" (the paper's two-directional rendering) exists as a GL pass only.
    opts.method = *parse_drr_method(a, "method", "exact", backend, false);
    if (a.has("step-vox") && opts.method != DrrMethod::Trilinear)
        throw UsageError("--step-vox applies to --method trilinear only");
    opts.step_vox = a.number_or("step-vox", 1.0, 1e-3, 8.0);
    opts.roi = a.rect_or_empty("roi");
    const double mu_water = a.number_or("mu-water", kMuWaterPerMm, 1e-6, 1.0);
    if (mode != DrrMode::Full && !a.has("tumor")) throw UsageError("--mode " + a.str("mode") + " needs --tumor MASK");
    if (a.has("structure") && !a.has("tumor")) throw UsageError("--structure names a structure of the --tumor RTSTRUCT");

    // Read and check every input before anything is written.
    const CbctGeometry g = read_geometry_arg(a, geometry_path);
    const RectI detector{0, 0, g.detector.cols, g.detector.rows};
    if (!opts.roi.empty() && !detector.contains(opts.roi))
        throw UsageError("--roi " + a.str("roi") + " is not inside the " + std::to_string(g.detector.cols) + "x" +
                         std::to_string(g.detector.rows) + " detector of " + geometry_path);
    CaseInfo case_info;
    VolumeF hu = read_ct_input(ct_path, a.str_or("series", ""), &case_info);
    VolumeU8 label;
    if (a.has("tumor")) label = read_tumor_input(a.str("tumor"), a.str_or("structure", ""), hu, case_info);
    if (mode == DrrMode::TumorFree) hu = make_tumor_free_hu(hu, label);
    if (mode == DrrMode::TumorOnly) hu = make_tumor_only_hu(hu, label);
    const MuVolume vol = make_mu_volume(hu_volume_to_mu(hu, mu_water));
    hu = VolumeF();  // the HU copy is not needed any more

    // GL: one headless context, the volume uploaded once, then one pass per projection.
    std::unique_ptr<GlContext> gl_ctx;
    std::unique_ptr<GlVolume> gl_vol;
    std::unique_ptr<GlDrr> gl_drr;
    if (use_gl) {
        gl_ctx = GlContext::create_headless();
        gl_vol = std::make_unique<GlVolume>(vol);
        gl_drr = std::make_unique<GlDrr>(*gl_ctx);
        std::printf("drr: GL %s\n", gl_ctx->describe().c_str());
    }
    auto render = [&](const ViewGeometry& view) {
        if (!use_gl) return render_drr_cpu(vol, view, opts);
        return gl_drr->render(*gl_vol, view, opts);
    };

    for (std::size_t i = 0; i < g.projections.size(); ++i) check_source_outside(vol.mu.grid, ViewGeometry::make(g, i));

    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec || !std::filesystem::is_directory(out_dir)) throw InputError(out_dir, "cannot create the output folder");

    const bool tty = isatty(fileno(stderr));
    const std::size_t n = g.projections.size();
    std::vector<double> render_s;
    float level = 0.0f, window = 0.0f;
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < n; ++i) {
        const ViewGeometry view = ViewGeometry::make(g, i);
        const auto t0 = std::chrono::steady_clock::now();
        const ImageF img = render(view);
        render_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        // One window/level for the whole series (from the first DRR), so previews compare.
        if (i == 0) {
            auto_window_level(img, level, window);
            if (!(window > 0.0f)) {
                const float hi = *std::max_element(img.px.begin(), img.px.end());
                level = 0.5f * hi;
                window = hi > 0.0f ? hi : 1.0f;
            }
        }
        write_exr(numbered(out_dir, i, "exr"), img);
        write_png_preview(numbered(out_dir, i, "png"), img, level, window);
        if (tty)
            std::fprintf(stderr, "\rdrr %zu/%zu  angle %7.2f deg  %.3f s/DRR", i + 1, n, g.projections[i].angle_deg,
                         render_s.back());
    }
    if (tty) std::fputc('\n', stderr);
    const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::vector<double> sorted = render_s;
    std::sort(sorted.begin(), sorted.end());
    const double median_s = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
    const RectI roi = opts.roi.empty() ? detector : opts.roi;
    std::printf("drr: wrote %zu DRRs (%dx%d, %s %s, %s) to %s; render median %.4f s/DRR, total %.2f s\n", n, roi.w,
                roi.h, to_string(backend).c_str(), to_string(opts.method).c_str(),
                mode == DrrMode::Full ? "full" : mode == DrrMode::TumorFree ? "tumor-free" : "tumor-only", out_dir.c_str(),
                median_s, total_s);
    return 0;
}

}  // namespace lt
