#include "sim/acquisition.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>

#include "core/errors.h"
#include "core/parallel.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "renderer/attenuation.h"
#include "sim/static_projector.h"

namespace lt::sim {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool full_circle(const SynthConfig& c) { return std::abs(c.arc_deg) >= 360.0 - 1e-9; }

std::string projection_name(int i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "projections/proj_%04d.exr", i);
    return buf;
}

}  // namespace

SynthConfig preset_config(const std::string& preset) {
    SynthConfig c;
    c.preset = preset;
    if (preset == "clinical") return c;
    if (preset == "small") {
        // A small-field CBCT (issue #4): 128^2 detector pixels of 1.6 mm (the clinical 0.8 mm
        // binned 2x2), 1.04 mm at the isocentre, which sits at the planned tumour centre (the
        // default), so the 133 mm field holds the tumour through the breathing at every angle
        // (the body is truncated laterally, as on a clinical CBCT). The CT keeps the clinical
        // preset's 461 mm axial field at 2.4 mm and covers 200 mm along z at 2.5 mm: every ray
        // that reaches the detector crosses the grid's x and y faces >= 6.8 mm inside its z faces
        // (tests/sim/synth_cli_test.cpp). The 3.2 mm pixel (2.1 mm at the isocentre) and
        // 3.6x3.6x5 mm CT this replaces made a 2 mm tolerance one pixel wide.
        c.ct_size = {192, 192, 80};
        c.ct_spacing_mm = {2.4, 2.4, 2.5};
        c.detector = DetectorSpec{128, 128, 1.6, 1.6};
        c.projections = 72;
        c.project_downsample_xy = 1;
        c.project_downsample_z = 1;
        c.detector_binning = 1;
        c.physics.photons_per_pixel = 3.0e4 * 4.0;  // the clinical dose per area: 4x its pixel area
        c.physics.blur_px = 0.3;                    // the clinical scintillator's 0.48 mm sigma
        return c;
    }
    throw UsageError("unknown preset '" + preset + "' (expected small or clinical)");
}

void apply_variant(SynthConfig& c, const std::string& v) {
    c.variant = v;
    if (v == "none") return;
    if (v == "fast-breathing") {
        c.breathing.amplitude_si_mm = 25.0;
        c.breathing.amplitude_ap_mm = 8.0;
        c.breathing.period_s = 3.0;
        return;
    }
    if (v == "small-tumor-low-dose") {
        c.phantom.tumor_diameter_mm = 12.0;
        c.physics.photons_per_pixel *= 0.15;
        return;
    }
    if (v == "near-spine") {
        c.phantom.tumor_lobe = "near-spine";
        return;
    }
    throw UsageError("unknown variant '" + v + "' (expected fast-breathing, small-tumor-low-dose or near-spine)");
}

double projection_angle_deg(const SynthConfig& c, int i) {
    const int n = c.projections;
    const double frac = full_circle(c) ? double(i) / n : (n > 1 ? double(i) / (n - 1) : 0.0);
    return c.start_deg + c.arc_deg * frac;
}

double projection_time_s(const SynthConfig& c, int i) {
    const int n = c.projections;
    const double frac = full_circle(c) ? double(i) / n : (n > 1 ? double(i) / (n - 1) : 0.0);
    return c.duration_s * frac;
}

bool add_tumor_projection(const Tumor& t, const glm::dvec3& shift, double delta_mu, const ViewGeometry& view,
                          ImageF& img, glm::dvec2& centroid) {
    double c0 = 1e30, c1 = -1e30, r0 = 1e30, r1 = -1e30;
    for (int k = 0; k < 8; ++k) {
        const glm::dvec3 p((k & 1) ? t.bounds.hi.x : t.bounds.lo.x, (k & 2) ? t.bounds.hi.y : t.bounds.lo.y,
                           (k & 4) ? t.bounds.hi.z : t.bounds.lo.z);
        glm::dvec2 cr;
        if (!view.project(p + shift, cr)) return false;
        c0 = std::min(c0, cr.x), c1 = std::max(c1, cr.x);
        r0 = std::min(r0, cr.y), r1 = std::max(r1, cr.y);
    }
    // The box of the projected corners contains the shadow (convex hull property).
    const int x0 = std::max(0, int(std::floor(c0)) - 1), x1 = std::min(view.cols - 1, int(std::ceil(c1)) + 1);
    const int y0 = std::max(0, int(std::floor(r0)) - 1), y1 = std::min(view.rows - 1, int(std::ceil(r1)) + 1);
    const glm::dvec3 from = view.source_mm - shift;  // move the rays instead of the tumour
    double sw = 0.0, sc = 0.0, sr = 0.0;
    for (int r = y0; r <= y1; ++r)
        for (int c = x0; c <= x1; ++c) {
            double chord = 0.0;
            for (int b = 0; b < 3; ++b)
                for (int a = 0; a < 3; ++a) {
                    const glm::dvec3 q = view.pixel_to_world(c + (a - 1) / 3.0, r + (b - 1) / 3.0) - shift;
                    const double len = glm::length(q - from);
                    chord += t.chord_mm(from, (q - from) / len, len);
                }
            const double v = delta_mu * chord / 9.0;
            if (v == 0.0) continue;
            img.at(c, r) += float(v);
            sw += v;
            sc += v * c;
            sr += v * r;
        }
    if (!(sw > 0.0)) return false;
    centroid = glm::dvec2(sc / sw, sr / sw);
    return true;
}

SynthReport run_synth(const SynthConfig& c, const std::string& out_dir, const ProgressFn& progress) {
    const auto t_start = std::chrono::steady_clock::now();
    SynthReport rep;
    namespace fs = std::filesystem;
    if (c.projections < 1) throw UsageError("at least one projection is needed");
    std::error_code ec;
    if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec))
        throw UsageError("--out " + out_dir + ": exists and is not a folder");

    // Isocentre at the planned tumour position unless given; the CT follows it along z.
    const glm::dvec3 nominal = c.phantom.tumor_centre_mm ? *c.phantom.tumor_centre_mm : lobe_centre_mm(c.phantom.tumor_lobe);
    const glm::dvec3 iso = c.isocenter_mm ? *c.isocenter_mm : glm::round(nominal);
    rep.isocenter_mm = iso;
    GridGeometry grid;
    grid.size = c.ct_size;
    grid.spacing_mm = c.ct_spacing_mm;
    const glm::dvec3 centre(0.0, 10.0, iso.z);
    grid.origin_mm = centre - 0.5 * glm::dvec3(grid.size[0] - 1, grid.size[1] - 1, grid.size[2] - 1) * grid.spacing_mm;

    // Motion first: a bad trace fails before any work.
    BreathingTrace trace = BreathingTrace::still();
    const double last_time = projection_time_s(c, c.projections - 1);
    if (!c.trace_csv.empty()) {
        trace = BreathingTrace::from_csv(c.trace_csv);
        if (trace.end_time_s() < last_time)
            throw InputError(c.trace_csv, "the trace ends at " + std::to_string(trace.end_time_s()) +
                                              " s, before the last projection at " + std::to_string(last_time) + " s");
    } else if (c.motion) {
        BreathingParams bp = c.breathing;
        bp.seed = c.seed;
        trace = BreathingTrace::lujan(bp, c.duration_s);
    }

    PhantomParams pp = c.phantom;
    pp.seed = c.seed;
    Phantom ph = build_phantom(pp, grid);
    rep.tumor_centroid_mm = ph.tumor.centroid_mm;
    rep.tumor_volume_mm3 = ph.tumor.volume_mm3;

    // The folder only once the inputs proved good (a bad trace or tumour leaves nothing).
    fs::create_directories(fs::path(out_dir) / "projections", ec);
    if (ec) throw UsageError("--out " + out_dir + ": cannot create the folder (" + ec.message() + ")");
    write_metaimage((fs::path(out_dir) / "ct.mha").string(), ph.ct_hu, MetaElementType::Short, true);
    write_metaimage((fs::path(out_dir) / "tumor.mha").string(), ph.label, true);

    // The static anatomy at the CBCT's effective energy, coarse copy for projection.
    VolumeF mu = std::move(ph.static_hu);
    for (auto& v : mu.voxels) v = c.energy.mu(v);
    const StaticProjector projector(c.project_downsample_xy > 1 || c.project_downsample_z > 1
                                        ? downsample_mean(mu, c.project_downsample_xy, c.project_downsample_z)
                                        : mu,
                                    c.step_vox);
    mu = VolumeF();
    rep.phantom_s = seconds_since(t_start);

    CbctGeometry geom;
    geom.sad_mm = c.sad_mm;
    geom.sid_mm = c.sid_mm;
    geom.detector = c.detector;
    geom.isocenter_mm = iso;
    geom.values = ProjectionValues::LineIntegral;
    geom.base_dir = out_dir;
    for (int i = 0; i < c.projections; ++i)
        geom.projections.push_back({projection_name(i), -1, projection_angle_deg(c, i), projection_time_s(c, i),
                                    c.detector_offset_mm});
    int bin = c.detector_binning;
    if (bin < 1 || c.detector.cols % bin != 0 || c.detector.rows % bin != 0) bin = 1;
    CbctGeometry geom_binned = geom;
    geom_binned.detector.cols /= bin;
    geom_binned.detector.rows /= bin;
    geom_binned.detector.pixel_u_mm *= bin;
    geom_binned.detector.pixel_v_mm *= bin;

    const DetectorModel detector(c.physics, c.detector.cols, c.detector.rows, c.detector.pixel_u_mm, c.seed);
    const double delta_mu = c.energy.mu(ph.tumor.hu) - c.energy.mu(ph.lung_hu_at_tumor);

    std::vector<GroundTruthRow> gt(c.projections);
    std::mutex progress_mutex;
    int done = 0;
    const auto t_proj = std::chrono::steady_clock::now();
    parallel_for(c.projections, [&](int b, int e) {
        for (int i = b; i < e; ++i) {
            const ViewGeometry view = ViewGeometry::make(geom, std::size_t(i));
            ImageF p = projector.project(ViewGeometry::make(geom_binned, std::size_t(i)));
            if (bin > 1) p = upsample_binned(p, bin, c.detector.cols, c.detector.rows);
            const glm::dvec3 disp = trace.displacement_mm(geom.projections[i].time_s);
            glm::dvec2 cr;
            if (!add_tumor_projection(ph.tumor, disp, delta_mu, view, p, cr))
                throw UsageError("the tumour is not on the detector at projection " + std::to_string(i) +
                                 " (check --isocenter-mm and --detector-offset-mm)");
            Rng rng(hash_combine(c.seed, 0xD37u, std::uint64_t(i)));
            const ImageF measured = detector.measure(p, rng);
            write_exr((fs::path(out_dir) / geom.projections[i].file).string(), measured);
            GroundTruthRow& row = gt[i];
            row.index = i;
            row.angle_deg = geom.projections[i].angle_deg;
            row.time_s = geom.projections[i].time_s;
            row.u_px = cr.x;
            row.v_px = cr.y;
            row.tumor_mm = ph.tumor.centroid_mm + disp;
            row.displacement_mm = disp;
            if (progress) {
                std::lock_guard<std::mutex> lock(progress_mutex);
                progress(++done, c.projections);
            }
        }
    }, 1);
    rep.projections_s = seconds_since(t_proj);

    write_groundtruth_csv((fs::path(out_dir) / "groundtruth.csv").string(), gt);
    write_geometry_json((fs::path(out_dir) / "geometry.json").string(), geom);

    if (c.preview) {
        // Projection 0 next to the plain DRR (CT's own mu, tumour included) at that angle.
        const ViewGeometry view = ViewGeometry::make(geom, std::size_t(0));
        const ImageF proj = load_projection(geom, 0);
        VolumeF ct_mu = ph.ct_hu;
        for (auto& v : ct_mu.voxels) v = hu_to_mu(v);
        const ImageF drr = StaticProjector(ct_mu).project(view);
        float level, window;
        auto_window_level(proj, level, window);
        write_png_preview((fs::path(out_dir) / "preview_projection.png").string(), proj, level, window);
        auto_window_level(drr, level, window);
        write_png_preview((fs::path(out_dir) / "preview_drr.png").string(), drr, level, window);
    }
    rep.total_s = seconds_since(t_start);
    return rep;
}

}  // namespace lt::sim
