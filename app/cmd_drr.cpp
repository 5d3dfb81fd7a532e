// lungtrack drr: CPU reference DRRs of a CT for every projection of a geometry.json.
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
#include "app/format.h"
#include "app/progress.h"
#include "core/atomic_file.h"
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

// The attenuation volume to project: the CT (its tumour-free or tumour-only version) in mu.
MuVolume read_drr_volume(const Args& a, const std::string& ct_path, DrrMode mode, double mu_water) {
    CaseInfo case_info;
    VolumeF hu = read_ct_input(ct_path, a.str_or("series", ""), &case_info);
    VolumeU8 label;
    if (a.has("tumor")) label = read_tumor_input(a.str("tumor"), a.str_or("structure", ""), hu, case_info);
    if (mode == DrrMode::TumorFree) hu = make_tumor_free_hu(hu, label);
    if (mode == DrrMode::TumorOnly) hu = make_tumor_only_hu(hu, label);
    return make_mu_volume(hu_volume_to_mu(hu, mu_water));
}

// CPU, or GL: one headless context, the volume uploaded once, then one pass per projection.
class DrrRenderer {
public:
    DrrRenderer(const MuVolume& vol, const DrrOptions& opts, bool use_gl) : vol_(vol), opts_(opts) {
        if (!use_gl) return;
        ctx_ = GlContext::create_headless();
        gl_vol_ = std::make_unique<GlVolume>(vol);
        drr_ = std::make_unique<GlDrr>(*ctx_);
        std::printf("drr: GL %s\n", ctx_->describe().c_str());
    }
    ImageF render(const ViewGeometry& view) const {
        return drr_ ? drr_->render(*gl_vol_, view, opts_) : render_drr_cpu(vol_, view, opts_);
    }

private:
    const MuVolume& vol_;
    DrrOptions opts_;
    std::unique_ptr<GlContext> ctx_;
    std::unique_ptr<GlVolume> gl_vol_;
    std::unique_ptr<GlDrr> drr_;
};

// One window/level for the whole series (from the first DRR), so previews compare.
void series_window_level(const ImageF& first, float& level, float& window) {
    auto_window_level(first, level, window);
    if (window > 0.0f) return;
    const float hi = *std::max_element(first.px.begin(), first.px.end());
    level = 0.5f * hi;
    window = hi > 0.0f ? hi : 1.0f;
}

// Renders and writes drr_NNNN.exr and .png per projection; returns the render times (s).
std::vector<double> render_series(const CbctGeometry& g, const DrrRenderer& drr, const std::string& out_dir) {
    const std::size_t n = g.projections.size();
    std::vector<double> render_s;
    float level = 0.0f, window = 0.0f;
    Progress bar("drr", n, false);
    for (std::size_t i = 0; i < n; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const ImageF img = drr.render(ViewGeometry::make(g, i));
        render_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        if (i == 0) series_window_level(img, level, window);
        write_exr(numbered(out_dir, i, "exr"), img);
        write_png_preview(numbered(out_dir, i, "png"), img, level, window);
        bar.update(i + 1, format_double("angle %7.2f deg", g.projections[i].angle_deg) +
                              format_double("  %.3f s/DRR", render_s.back()));
    }
    return render_s;
}

}  // namespace

int cmd_drr(const CommandArgs& argv) {
    const Args a(argv, {"ct", "series", "geometry", "out", "tumor", "structure", "mode", "method", "step-vox", "roi", "mu-water", "isocenter-mm",
                        "backend"});
    const BackendKind backend = resolve_backend(parse_backend(a, BackendAsk::Cpu), "drr");
    const std::string ct_path = a.str("ct"), geometry_path = a.str("geometry"), out_dir = a.str("out");
    const DrrMode mode = parse_mode(a.str_or("mode", "full"));
    DrrOptions opts;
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
    const MuVolume vol = read_drr_volume(a, ct_path, mode, mu_water);
    const DrrRenderer drr(vol, opts, backend == BackendKind::Gl);
    for (std::size_t i = 0; i < g.projections.size(); ++i) check_source_outside(vol.mu.grid, ViewGeometry::make(g, i));

    create_output_folder(out_dir);

    const auto start = std::chrono::steady_clock::now();
    std::vector<double> sorted = render_series(g, drr, out_dir);
    const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::sort(sorted.begin(), sorted.end());
    const double median_s = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
    const RectI roi = opts.roi.empty() ? detector : opts.roi;
    std::printf("drr: wrote %zu DRRs (%dx%d, %s %s, %s) to %s; render median %.4f s/DRR, total %.2f s\n", sorted.size(), roi.w,
                roi.h, to_string(backend).c_str(), to_string(opts.method).c_str(),
                mode == DrrMode::Full ? "full" : mode == DrrMode::TumorFree ? "tumor-free" : "tumor-only", out_dir.c_str(),
                median_s, total_s);
    return 0;
}

}  // namespace lt
