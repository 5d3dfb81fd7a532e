// DRR rows of `lungtrack bench` (paper, Table I: CPU ray casting vs GPU two-directional).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/bench/bench_sections.h"
#include "app/format.h"
#include "core/errors.h"
#include "renderer/drr_cpu.h"
#include "renderer/gl_context.h"
#include "renderer/gl_drr.h"

namespace lt::bench {
namespace fs = std::filesystem;

ImageF upsample_binned(const ImageF& coarse, int b, int cols, int rows) {
    // Coarse pixel C is centred on fine pixel b*C + (b-1)/2 (tracking/tracker.h binned_view).
    ImageF out(cols, rows);
    const double off = 0.5 * (b - 1);
    for (int r = 0; r < rows; ++r) {
        const double y = std::clamp((r - off) / b, 0.0, double(coarse.height - 1));
        const int y0 = std::min(int(y), coarse.height - 1), y1 = std::min(y0 + 1, coarse.height - 1);
        const double fy = y - y0;
        for (int c = 0; c < cols; ++c) {
            const double x = std::clamp((c - off) / b, 0.0, double(coarse.width - 1));
            const int x0 = std::min(int(x), coarse.width - 1), x1 = std::min(x0 + 1, coarse.width - 1);
            const double fx = x - x0;
            out.at(c, r) = float((1 - fy) * ((1 - fx) * coarse.at(x0, y0) + fx * coarse.at(x1, y0)) +
                                 fy * ((1 - fx) * coarse.at(x0, y1) + fx * coarse.at(x1, y1)));
        }
    }
    return out;
}

ImageError compare_images(const ImageF& img, const ImageF& ref) {
    if (img.width != ref.width || img.height != ref.height)
        throw UsageError("compare_images: " + std::to_string(img.width) + "x" + std::to_string(img.height) + " vs " +
                         std::to_string(ref.width) + "x" + std::to_string(ref.height));
    double d2 = 0.0, r2 = 0.0, mx = 0.0;
    for (std::size_t k = 0; k < ref.px.size(); ++k) {
        const double d = double(img.px[k]) - double(ref.px[k]);
        d2 += d * d;
        r2 += double(ref.px[k]) * double(ref.px[k]);
        mx = std::max(mx, std::abs(d));
        if (!std::isfinite(d)) mx = INFINITY;
    }
    const double n = double(ref.px.size());
    ImageError e;
    e.rms = std::sqrt(d2 / n);
    e.max_abs = mx;
    e.rel_rms_pct = r2 > 0.0 ? 100.0 * std::sqrt(d2 / r2) : NAN;
    return e;
}

namespace {

BenchRow drr_row(const std::string& section, const std::string& variant, const std::string& engine, const Timing& t,
                 const ImageF& img, const ImageF& ref) {
    BenchRow r;
    r.section = section;
    r.variant = variant;
    r.engine = engine;
    r.time = t;
    const ImageError e = compare_images(img, ref);
    r.err_rms = e.rms;
    r.err_max = e.max_abs;
    r.rel_rms_pct = e.rel_rms_pct;
    return r;
}

// plastimatch writes .pfm top row first (DESIGN.md "Anchors"), the integral divided by 10.
ImageF read_plastimatch_pfm(const std::string& path, int cols, int rows) {
    std::ifstream f(path, std::ios::binary);
    std::string magic;
    int w = 0, h = 0;
    double scale = 0.0;
    if (!(f >> magic >> w >> h >> scale) || magic != "Pf" || w != cols || h != rows)
        throw InputError(path, "not the expected " + std::to_string(cols) + "x" + std::to_string(rows) + " grey PFM");
    f.get();
    ImageF img(w, h);
    if (!f.read(reinterpret_cast<char*>(img.px.data()), std::streamsize(img.px.size() * sizeof(float))))
        throw InputError(path, "truncated PFM data");
    if (scale > 0) throw InputError(path, "big-endian PFM not expected from plastimatch here");
    for (float& v : img.px) v *= 10.0f;
    return img;
}

// Its self-reported render time ("Total time" line), which like ours excludes reading the CT.
double parse_total_time(const std::string& log_path) {
    std::ifstream f(log_path);
    std::string line;
    while (std::getline(f, line)) {
        const auto p = line.find("Total time");
        if (p == std::string::npos) continue;
        const auto q = line.find_first_of("0123456789", p);
        if (q != std::string::npos) return std::atof(line.c_str() + q);
    }
    return NAN;
}

std::string shell_quote(const std::string& s) {
    std::string o = "'";
    for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return o + "'";
}

void bench_plastimatch(const BenchConfig& cfg, const BenchInputs& in, const ViewGeometry& view, const ImageF& ref,
                       BenchReport& rep) {
    const CbctGeometry& g = in.geometry;
    if (view.cols != view.rows) {
        rep.notes.push_back("plastimatch rows skipped: its -r/-c order is only verified for square detectors here");
        return;
    }
    for (const char* alg : {"exact", "uniform"}) {
        const fs::path dir = fs::path(cfg.work_dir) / (std::string("plastimatch_") + alg);
        fs::create_directories(dir);
        const fs::path log = dir / "log.txt";
        // Angle: theirs = 90 deg - ours, given in radians to -y (DESIGN.md "Anchors").
        const double y_rad = (90.0 - cfg.drr_angle_deg) * M_PI / 180.0;
        std::ostringstream cmd;
        cmd << "plastimatch drr -A cpu -i " << alg << " -P none -t pfm -r \"" << view.rows << " " << view.cols
            << "\" -z \"" << view.rows * view.pixel_v_mm << " " << view.cols * view.pixel_u_mm << "\" --sad "
            << g.sad_mm << " --sid " << g.sid_mm << " -o \"" << g.isocenter_mm.x << " " << g.isocenter_mm.y << " "
            << g.isocenter_mm.z << "\" -y " << format_double("%.12g", y_rad) << " -a 1 -O " << shell_quote(dir.string() + "/")
            << " " << shell_quote(in.mu_path) << " > " << shell_quote(log.string()) << " 2>&1";
        std::vector<double> wall, render;
        for (int i = 0; i < cfg.warmup + cfg.repeats; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            const int rc = std::system(cmd.str().c_str());
            const double s = seconds_since(t0);
            if (rc != 0) {
                rep.notes.push_back(std::string("plastimatch ") + alg + " failed (status " + std::to_string(rc) +
                                    "), see " + log.string());
                return;
            }
            if (i >= cfg.warmup) wall.push_back(s), render.push_back(parse_total_time(log.string()));
        }
        const ImageF img = read_plastimatch_pfm((dir / "0000.pfm").string(), view.cols, view.rows);
        const bool have_render = std::isfinite(render[0]);
        const Timing tw = summarize(wall);
        BenchRow r = drr_row("drr", std::string(alg) + (std::string(alg) == "exact" ? " (Siddon)" : " (uniform steps)"),
                             "plastimatch", have_render ? summarize(render) : tw, img, ref);
        r.note = (have_render ? "its own render time; " : "process wall time; ") +
                 std::string("whole process ") + format_double("%.2f", tw.median_s) + " s";
        rep.rows.push_back(r);
    }
}

// The GL passes against the same reference: exact DDA, ray march per step, two-directional slices.
void gl_drr_rows(const BenchConfig& cfg, const MuVolume& vol, const ViewGeometry& view, const ImageF& ref, BenchReport& rep) {
    std::fprintf(cfg.log, "bench: GL DRR rows (%s)\n", cfg.gl_engine.c_str());
    std::fflush(cfg.log);
    cfg.gl->make_current();
    const auto t0 = std::chrono::steady_clock::now();
    GlVolume glv(vol);
    GlDrr drr(*cfg.gl);
    const double upload_s = seconds_since(t0);
    const int gl_repeats = std::max(1, std::min(cfg.repeats, 3));  // llvmpipe is slow; medians of 3 suffice
    auto gtime = [&](const std::function<void()>& fn) { return time_runs(1, gl_repeats, fn); };
    ImageF img;
    const Timing te = gtime([&] { img = drr.exact(glv, view); });
    BenchRow re = drr_row("drr", "exact (DDA per pixel)", cfg.gl_engine, te, img, ref);
    re.peer = "cpu: exact (Siddon/Jacobs)";
    re.note = "volume upload + shader build " + format_double("%.2f", upload_s) + " s, once";
    rep.rows.push_back(re);
    for (double s : cfg.quick ? std::vector<double>{1.0} : std::vector<double>{0.5, 1.0, 2.0}) {
        GlRaymarchOptions o;
        o.step_vox = s;
        const Timing t = gtime([&] { img = drr.raymarch(glv, view, o); });
        BenchRow r = drr_row(s == 1.0 ? "drr" : "sweep-drr", "ray march step " + format_double("%g", s), cfg.gl_engine, t, img, ref);
        r.knob_name = "step_vox";
        r.knob = s;
        if (s == 1.0) r.peer = "cpu: trilinear step 1";
        rep.rows.push_back(r);
    }
    const Timing ts = gtime([&] { img = drr.slices(glv, view); });
    BenchRow rs = drr_row("drr", "two-directional slices", cfg.gl_engine, ts, img, ref);
    rs.peer = "cpu: exact (Siddon/Jacobs)";
    rep.rows.push_back(rs);
    cfg.gl->check("bench GL DRR");
}

}  // namespace

void bench_drr(const BenchConfig& cfg, const BenchInputs& in, BenchReport& rep) {
    const ViewGeometry view = ViewGeometry::make(in.geometry, cfg.drr_angle_deg);
    const MuVolume& vol = in.scene.full;
    auto time = [&](const std::function<void()>& fn) { return time_runs(cfg.warmup, cfg.repeats, fn); };
    std::fprintf(cfg.log, "bench: DRR rows (%dx%d detector, %dx%dx%d CT)\n", view.cols, view.rows, vol.mu.grid.size[0],
                 vol.mu.grid.size[1], vol.mu.grid.size[2]);
    std::fflush(cfg.log);

    ImageF ref;
    DrrOptions exact;
    const Timing t_exact = time([&] { ref = render_drr_cpu(vol, view, exact); });
    BenchRow r0 = drr_row("drr", "exact (Siddon/Jacobs)", "cpu", t_exact, ref, ref);
    r0.peer = "plastimatch: exact (Siddon)";
    r0.note = "the reference";
    rep.rows.push_back(r0);

    const std::vector<double> steps = cfg.quick ? std::vector<double>{0.5, 1, 2} : std::vector<double>{0.25, 0.5, 1, 2, 4};
    for (double s : steps) {
        ImageF img;
        DrrOptions o;
        o.method = DrrMethod::Trilinear;
        o.step_vox = s;
        const Timing t = time([&] { img = render_drr_cpu(vol, view, o); });
        BenchRow r = drr_row(s == 1.0 ? "drr" : "sweep-drr", "trilinear step " + format_double("%g", s), "cpu", t, img, ref);
        r.knob_name = "step_vox";
        r.knob = s;
        if (s == 1.0) r.peer = "plastimatch: uniform (uniform steps)";
        rep.rows.push_back(r);
    }
    for (int b : {2, 4}) {
        const ViewGeometry bv = binned_view(view, b);
        for (const bool tri : {false, true}) {
            ImageF coarse;
            DrrOptions o;
            if (tri) o.method = DrrMethod::Trilinear, o.step_vox = 1.0;
            const Timing t = time([&] { coarse = render_drr_cpu(vol, bv, o); });
            BenchRow r = drr_row("sweep-drr", std::string(tri ? "trilinear step 1" : "exact") + ", binning " + std::to_string(b),
                                 "cpu", t, upsample_binned(coarse, b, view.cols, view.rows), ref);
            r.knob_name = "binning";
            r.knob = b;
            r.note = "rendered at " + std::to_string(bv.cols) + "x" + std::to_string(bv.rows) + ", bilinear back";
            rep.rows.push_back(r);
        }
    }

    if (cfg.gl) gl_drr_rows(cfg, vol, view, ref, rep);

    if (cfg.plastimatch) {
        std::fprintf(cfg.log, "bench: plastimatch drr rows\n");
        std::fflush(cfg.log);
        bench_plastimatch(cfg, in, view, ref, rep);
    }
}

}  // namespace lt::bench
