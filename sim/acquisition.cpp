#include "sim/acquisition.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

#include "core/atomic_file.h"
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

std::string json_vec(const glm::dvec3& v) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "[%.17g, %.17g, %.17g]", v.x, v.y, v.z);
    return buf;
}

std::string json_num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

// truth.json: every patient change as drawn (what geometry.json and ct.mha do not say), and
// anatomy.csv: the breathing anatomy's state per projection.
void write_truth(const std::string& dir, const SynthConfig& c, const Tumor& planned, const Tumor& real,
                 const std::optional<SetupError>& setup, const AnatomyMotionParams& m,
                 const std::vector<double>& s0_mm, const std::vector<double>& s1_mm, const CbctGeometry& geom) {
    const PatientChanges& ch = c.changes;
    std::string j = "{\n  \"format\": \"lungtrack-synth-truth\", \"version\": 1,\n";
    j += "  \"seed\": " + std::to_string(c.seed) + ", \"preset\": \"" + c.preset + "\", \"variant\": \"" + c.variant + "\",\n";
    j += "  \"groundtruth_frame\": \"x_mm,y_mm,z_mm: the true tumour centroid in the planning CT's coordinates as "
         "geometry.json places them (setup error included); dx_mm..dz_mm: minus the planned centroid; u_px,v_px: the "
         "true tumour's projected centroid\",\n";
    if (ch.ct_rescan)
        j += "  \"ct_rescan\": {\"soft_gain\": " + json_num(ch.scan.soft_gain) + ", \"bone_gain\": " +
             json_num(ch.scan.bone_gain) + ", \"bone_threshold_hu\": " + json_num(ch.scan.bone_threshold_hu) +
             ", \"kernel_sigma_mm\": " + json_num(ch.scan.kernel_sigma_mm) + ", \"noise_hu\": " +
             json_num(ch.scan.noise_hu) + "},\n";
    else
        j += "  \"ct_rescan\": null,\n";
    if (setup)
        j += "  \"setup_error\": {\"shift_mm\": " + json_vec(setup->shift_mm) + ", \"rotation_deg\": " +
             json_vec(setup->rotation_deg) + ", \"isocenter_mm\": " + json_vec(setup->isocenter_mm) +
             ", \"convention\": \"room = iso + Rz*Ry*Rx*(planned - iso) + shift\"},\n";
    else
        j += "  \"setup_error\": null,\n";
    j += "  \"tumor\": {\"changed\": " + std::string(ch.tumor_change ? "true" : "false") +
         ", \"planned_centroid_mm\": " + json_vec(planned.centroid_mm) + ", \"planned_volume_mm3\": " +
         json_num(planned.volume_mm3) + ", \"true_centroid_mm\": " + json_vec(real.centroid_mm) +
         ", \"true_volume_mm3\": " + json_num(real.volume_mm3) + "},\n";
    if (ch.anatomy_motion) {
        j += "  \"anatomy_motion\": {\"diaphragm_gain\": " + json_num(m.diaphragm_gain) + ", \"reference_z_mm\": " +
             json_num(m.reference_z_mm) + ", \"lung_ap_gain\": " +
             json_num(m.lung_ap_gain) + ", \"chest_gain\": " + json_num(m.chest_gain) + ", \"lag_s\": " +
             json_num(m.lag_s) + ", \"heart_amplitude_mm\": " + json_num(m.heart_amplitude_mm) +
             ", \"heart_period_s\": " + json_num(m.heart_period_s) + ", \"diaphragm_dome_mm\": " +
             json_vec(diaphragm_dome_mm()) + ", \"per_projection\": \"anatomy.csv\"}\n";
    } else {
        j += "  \"anatomy_motion\": null\n";
    }
    j += "}\n";
    write_text_atomically(dir + "/truth.json", j);
    if (!ch.anatomy_motion) return;
    std::string csv = "index,time_s,lung_state_mm,diaphragm_state_mm,diaphragm_dz_mm,heart_shrink_mm\n";
    for (std::size_t i = 0; i < s0_mm.size(); ++i) {
        const double t = geom.projections[i].time_s;
        const double dz = anatomy_displacement_mm(diaphragm_dome_mm(), s0_mm[i], s1_mm[i], m).z;
        char buf[200];
        std::snprintf(buf, sizeof buf, "%zu,%.17g,%.17g,%.17g,%.17g,%.17g\n", i, t, s0_mm[i], s1_mm[i], dz,
                      m.heart_amplitude_mm * heart_contraction(t, m));
        csv += buf;
    }
    write_text_atomically(dir + "/anatomy.csv", csv);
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
    if (v == "realistic") {
        c.changes.ct_rescan = c.changes.setup_error = c.changes.anatomy_motion = c.changes.tumor_change = true;
        return;
    }
    throw UsageError("unknown variant '" + v +
                     "' (expected fast-breathing, small-tumor-low-dose, near-spine or realistic)");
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

    const PatientChanges& ch = c.changes;
    PhantomParams pp = c.phantom;
    pp.seed = c.seed;
    pp.keep_true_ct = ch.ct_rescan;
    Phantom ph = build_phantom(pp, grid);
    rep.tumor_centroid_mm = ph.tumor.centroid_mm;
    rep.tumor_volume_mm3 = ph.tumor.volume_mm3;
    if (ch.ct_rescan) {
        // The CT written is another scan of the true anatomy; the projections see static_hu.
        ph.ct_hu = planning_ct(ph.true_ct_hu, ch.scan, c.seed);
        ph.true_ct_hu = VolumeF();
    }
    // The patient on the couch: the tumour as it is today, where the anatomy really lies.
    Tumor tumor = ph.tumor;
    if (ch.tumor_change) {
        double factor = 1.0;
        if (ch.tumor_volume_factor) {
            factor = *ch.tumor_volume_factor;
        } else {
            Rng rng(hash_combine(c.seed, 0x7C5u));
            // Two statements: the operands of * are evaluated in an unspecified order.
            const double sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
            factor = 1.0 + sign * rng.uniform(0.05, 0.15);
        }
        tumor = changed_tumor(ph.tumor, factor, ch.tumor_reshape, c.seed);
    }
    rep.true_tumor_centroid_mm = tumor.centroid_mm;
    rep.true_tumor_volume_mm3 = tumor.volume_mm3;
    std::optional<SetupError> setup;
    if (ch.setup_error) {
        if (ch.setup_shift_mm || ch.setup_rotation_deg) {
            // An explicit error is exactly what was asked: a shift alone is a pure shift (the
            // part not given is zero, not the seed's random one).
            setup = SetupError{};
            setup->isocenter_mm = iso;
            if (ch.setup_shift_mm) setup->shift_mm = *ch.setup_shift_mm;
            if (ch.setup_rotation_deg) setup->rotation_deg = *ch.setup_rotation_deg;
        } else {
            setup = random_setup_error(c.seed, ch.max_setup_shift_mm, ch.max_setup_rotation_deg, iso);
        }
        rep.setup = *setup;
    }
    auto in_patient = [&](const ViewGeometry& v) { return setup ? setup->view_in_patient(v) : v; };

    // The folder only once the inputs proved good (a bad trace or tumour leaves nothing).
    create_output_folder((fs::path(out_dir) / "projections").string());
    write_metaimage((fs::path(out_dir) / "ct.mha").string(), ph.ct_hu, MetaElementType::Short, true);
    write_metaimage((fs::path(out_dir) / "tumor.mha").string(), ph.label, true);

    CbctGeometry geom;
    geom.sad_mm = c.sad_mm;
    geom.sid_mm = c.sid_mm;
    geom.detector = c.detector;
    geom.isocenter_mm = iso;
    geom.values = ProjectionValues::LineIntegral;
    geom.base_dir = out_dir;
    for (int i = 0; i < c.projections; ++i) {
        ProjectionEntry e;
        e.file = projection_name(i);
        e.angle_deg = projection_angle_deg(c, i);
        e.time_s = projection_time_s(c, i);
        e.offset_mm = c.detector_offset_mm;
        geom.projections.push_back(e);
    }
    int bin = c.detector_binning;
    if (bin < 1 || c.detector.cols % bin != 0 || c.detector.rows % bin != 0) bin = 1;
    CbctGeometry geom_binned = geom;
    geom_binned.detector.cols /= bin;
    geom_binned.detector.rows /= bin;
    geom_binned.detector.pixel_u_mm *= bin;
    geom_binned.detector.pixel_v_mm *= bin;

    // The lung around the tumour moves as the tumour (the trace); below it more, up to the diaphragm.
    AnatomyMotionParams anatomy_params = ch.anatomy;
    anatomy_params.reference_z_mm = ph.tumor.centroid_mm.z;
    // Breathing states of the anatomy per projection: in phase with the tumour (s0), and
    // lagging from the diaphragm down (s1).
    std::vector<double> s0_mm(std::size_t(c.projections), 0.0), s1_mm(std::size_t(c.projections), 0.0);
    if (ch.anatomy_motion)
        for (int i = 0; i < c.projections; ++i) {
            s0_mm[std::size_t(i)] = lung_state_mm(trace, geom.projections[i].time_s);
            s1_mm[std::size_t(i)] = diaphragm_state_mm(trace, geom.projections[i].time_s, anatomy_params);
        }

    // The static anatomy at the CBCT's effective energy, coarse copy for projection.
    VolumeF mu = std::move(ph.static_hu);
    for (auto& v : mu.voxels) v = c.energy.mu(v);
    if (c.project_downsample_xy > 1 || c.project_downsample_z > 1)
        mu = downsample_mean(mu, c.project_downsample_xy, c.project_downsample_z);
    std::unique_ptr<StaticProjector> projector;
    std::unique_ptr<BreathingAnatomy> anatomy;
    if (ch.anatomy_motion) {
        double lo = 0.0, hi = 0.0;
        for (const auto* v : {&s0_mm, &s1_mm})
            for (double x : *v) lo = std::min(lo, x), hi = std::max(hi, x);
        anatomy = std::make_unique<BreathingAnatomy>(mu, anatomy_params, lo, hi, c.step_vox);
        rep.phase_volumes = anatomy->states();
    } else {
        projector = std::make_unique<StaticProjector>(mu, c.step_vox);
    }
    mu = VolumeF();
    rep.phantom_s = seconds_since(t_start);

    const DetectorModel detector(c.physics, c.detector.cols, c.detector.rows, c.detector.pixel_u_mm, c.seed);
    const double delta_mu = c.energy.mu(tumor.hu) - c.energy.mu(ph.lung_hu_at_tumor);
    const float heart_delta_mu = c.energy.mu(40.0) - c.energy.mu(ph.lung_hu_at_tumor);

    std::vector<GroundTruthRow> gt(c.projections);
    std::mutex progress_mutex;
    int done = 0;
    // One projection; with breathing anatomy, per family f between its phase volumes
    // a[f] (weight 1 − w[f]) and b[f].
    using Pair = std::array<const StaticProjector*, 2>;
    auto render = [&](int i, const Pair& a, const Pair& b, const std::array<double, 2>& w) {
        const ViewGeometry view = in_patient(ViewGeometry::make(geom, std::size_t(i)));
        const ViewGeometry view_binned = in_patient(ViewGeometry::make(geom_binned, std::size_t(i)));
        ImageF p;
        if (anatomy) {
            p = anatomy->rest().project(view_binned);
            for (int f = 0; f < 2; ++f) {
                const ImageF pa = a[f]->project(view_binned), pb = b[f]->project(view_binned);
                for (std::size_t q = 0; q < p.px.size(); ++q)
                    p.px[q] += float((1.0 - w[f]) * pa.px[q] + w[f] * pb.px[q]);
            }
            anatomy->add_heartbeat(view_binned, s0_mm[std::size_t(i)], s1_mm[std::size_t(i)], geom.projections[i].time_s,
                                   heart_delta_mu, p);
        } else {
            p = projector->project(view_binned);
        }
        if (bin > 1) p = upsample_binned(p, bin, c.detector.cols, c.detector.rows);
        const glm::dvec3 disp = trace.displacement_mm(geom.projections[i].time_s);
        glm::dvec2 cr;
        if (!add_tumor_projection(tumor, disp, delta_mu, view, p, cr))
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
        // Where the tumour really is, in the planning CT's coordinates as geometry.json places
        // them (the setup error included); the displacement is from the planned centroid.
        row.tumor_mm = tumor.centroid_mm + disp;
        if (setup) row.tumor_mm = setup->to_room(row.tumor_mm);
        row.displacement_mm = ch.any() ? row.tumor_mm - ph.tumor.centroid_mm : disp;
        if (progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);
            progress(++done, c.projections);
        }
    };
    const auto t_proj = std::chrono::steady_clock::now();
    if (!anatomy) {
        parallel_for(c.projections, [&](int b, int e) {
            for (int i = b; i < e; ++i) render(i, {}, {}, {});
        }, 1);
    } else {
        // Projections grouped by the in-phase family's pair of phase volumes, in state order;
        // the lagging family's states follow closely (a lag is a short shift), so a cache of
        // its phase volumes keeps each one warped about once.
        struct Where {
            std::array<int, 2> k;
            std::array<double, 2> w;
        };
        std::vector<Where> where(std::size_t(c.projections));
        std::vector<int> order(std::size_t(c.projections));
        for (int i = 0; i < c.projections; ++i) {
            Where& wh = where[std::size_t(i)];
            anatomy->bracket(s0_mm[std::size_t(i)], wh.k[0], wh.w[0]);
            anatomy->bracket(s1_mm[std::size_t(i)], wh.k[1], wh.w[1]);
            order[std::size_t(i)] = i;
        }
        std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return where[x].k[0] < where[y].k[0]; });
        std::array<std::map<int, std::unique_ptr<StaticProjector>>, 2> cache;
        for (std::size_t g0 = 0; g0 < order.size();) {
            const int k = where[order[g0]].k[0];
            std::size_t g1 = g0;
            while (g1 < order.size() && where[order[g1]].k[0] == k) ++g1;
            std::array<std::set<int>, 2> need;
            for (std::size_t q = g0; q < g1; ++q)
                for (int f = 0; f < 2; ++f) need[f].insert({where[order[q]].k[f], where[order[q]].k[f] + 1});
            for (int f = 0; f < 2; ++f) {
                for (auto it = cache[f].begin(); it != cache[f].end();)  // below what is needed: done
                    it = it->first < *need[f].begin() ? cache[f].erase(it) : std::next(it);
                for (int kk : need[f])
                    if (!cache[f].count(kk)) cache[f][kk] = anatomy->moving(f, kk);
            }
            parallel_for(int(g1 - g0), [&](int b, int e) {
                for (int q = b; q < e; ++q) {
                    const int i = order[g0 + std::size_t(q)];
                    const Where& wh = where[std::size_t(i)];
                    render(i, {cache[0].at(wh.k[0]).get(), cache[1].at(wh.k[1]).get()},
                           {cache[0].at(wh.k[0] + 1).get(), cache[1].at(wh.k[1] + 1).get()}, wh.w);
                }
            }, 1);
            g0 = g1;
        }
    }
    rep.projections_s = seconds_since(t_proj);

    if (ch.any()) write_truth(fs::path(out_dir).string(), c, ph.tumor, tumor, setup, anatomy_params, s0_mm, s1_mm, geom);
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
