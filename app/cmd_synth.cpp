// lungtrack synth: the digital dynamic thorax phantom and its simulated CBCT acquisition.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "app/args.h"
#include "app/commands.h"
#include "app/progress.h"
#include "core/errors.h"
#include "sim/acquisition.h"

namespace lt {
namespace {

glm::dvec3 vec3_option(const Args& a, const std::string& key, double limit) {
    const auto v = a.numbers(key, 3);
    for (double x : v)
        if (std::abs(x) > limit)
            throw UsageError("option --" + key + ": components must lie within ±" + std::to_string(int(limit)) + " mm");
    return {v[0], v[1], v[2]};
}

// The tumour and the breathing (its amplitudes, period and drift, or a recorded trace).
void apply_tumor_and_breathing(const Args& a, sim::SynthConfig& c) {
    c.phantom.tumor_diameter_mm = a.number_or("tumor-diameter-mm", c.phantom.tumor_diameter_mm, 5.0, 60.0);
    if (a.has("tumor-lobe")) {
        c.phantom.tumor_lobe = a.str("tumor-lobe");
        sim::lobe_centre_mm(c.phantom.tumor_lobe);  // validates the name now
    }
    if (a.has("tumor-center-mm")) c.phantom.tumor_centre_mm = vec3_option(a, "tumor-center-mm", 300.0);

    const bool amplitude_given = a.has("amplitude-si-mm") || a.has("amplitude-ap-mm") || a.has("amplitude-lr-mm") ||
                                 a.has("period-s") || a.has("drift-mm-per-min");
    c.breathing.amplitude_si_mm = a.number_or("amplitude-si-mm", c.breathing.amplitude_si_mm, 0.0, 50.0);
    c.breathing.amplitude_ap_mm = a.number_or("amplitude-ap-mm", c.breathing.amplitude_ap_mm, 0.0, 50.0);
    c.breathing.amplitude_lr_mm = a.number_or("amplitude-lr-mm", c.breathing.amplitude_lr_mm, 0.0, 50.0);
    c.breathing.period_s = a.number_or("period-s", c.breathing.period_s, 1.0, 20.0);
    c.breathing.drift_si_mm_per_min = a.number_or("drift-mm-per-min", c.breathing.drift_si_mm_per_min, -10.0, 10.0);
    c.trace_csv = a.str_or("trace", "");
    c.motion = !a.flag("no-motion");
    if (a.has("trace") && c.trace_csv.empty()) throw UsageError("option --trace: empty file name");
    if (!c.trace_csv.empty() && (amplitude_given || !c.motion))
        throw UsageError("--trace replaces the breathing model: do not combine it with --amplitude-*, --period-s, "
                         "--drift-mm-per-min or --no-motion");
    if (!c.motion && amplitude_given) throw UsageError("--no-motion contradicts the breathing options");
}

// The acquisition: physics, the arc and its timing, the detector offset, the isocentre.
void apply_acquisition(const Args& a, sim::SynthConfig& c) {
    c.physics.photons_per_pixel = a.number_or("photons", c.physics.photons_per_pixel, 10.0, 1e8);
    c.physics.spr = a.number_or("spr", c.physics.spr, 0.0, 5.0);
    c.physics.blur_px = a.number_or("blur-px", c.physics.blur_px, 0.0, 5.0);
    c.physics.noise = !a.flag("no-noise");
    if (!c.physics.noise && a.has("photons")) throw UsageError("--no-noise contradicts --photons");
    c.energy.bone_scale = a.number_or("bone-scale", c.energy.bone_scale, 0.2, 5.0);

    c.projections = a.int_or("projections", c.projections, 1, 5000);
    c.arc_deg = a.number_or("arc-deg", c.arc_deg, 1.0, 360.0);
    c.start_deg = a.number_or("start-deg", c.start_deg, -360.0, 360.0);
    c.duration_s = a.number_or("duration-s", c.duration_s, 0.1, 3600.0);
    if (a.has("detector-offset-mm")) {
        const auto v = a.numbers("detector-offset-mm", 2);
        const double half_u = 0.5 * c.detector.cols * c.detector.pixel_u_mm, half_v = 0.5 * c.detector.rows * c.detector.pixel_v_mm;
        if (std::abs(v[0]) > half_u || std::abs(v[1]) > half_v)
            throw UsageError("option --detector-offset-mm: the offset may not exceed half the detector");
        c.detector_offset_mm = {v[0], v[1]};
    }
    if (a.has("isocenter-mm")) c.isocenter_mm = vec3_option(a, "isocenter-mm", 300.0);
}

// Patient changes (issue #12): each on by its flag, by an option that sets it, or by
// --variant realistic.
void apply_patient_changes(const Args& a, sim::PatientChanges& ch) {
    ch.ct_rescan = ch.ct_rescan || a.flag("ct-rescan");
    ch.setup_error = ch.setup_error || a.flag("setup-error") || a.has("setup-shift-mm") || a.has("setup-rotation-deg");
    if (a.has("setup-shift-mm")) ch.setup_shift_mm = vec3_option(a, "setup-shift-mm", 20.0);
    if (a.has("setup-rotation-deg")) {
        const auto v = a.numbers("setup-rotation-deg", 3);
        for (double x : v)
            if (std::abs(x) > 10.0) throw UsageError("option --setup-rotation-deg: components must lie within ±10 degrees");
        ch.setup_rotation_deg = glm::dvec3(v[0], v[1], v[2]);
    }
    ch.tumor_change = ch.tumor_change || a.flag("tumor-change") || a.has("tumor-volume-change");
    if (a.has("tumor-volume-change"))
        ch.tumor_volume_factor = 1.0 + a.number_or("tumor-volume-change", 0.0, -50.0, 100.0) / 100.0;
    ch.anatomy_motion = ch.anatomy_motion || a.flag("anatomy-motion") || a.has("heartbeat-mm") ||
                        a.has("diaphragm-gain") || a.has("anatomy-lag-s");
    ch.anatomy.heart_amplitude_mm = a.number_or("heartbeat-mm", ch.anatomy.heart_amplitude_mm, 0.0, 10.0);
    ch.anatomy.diaphragm_gain = a.number_or("diaphragm-gain", ch.anatomy.diaphragm_gain, 0.0, 4.0);
    ch.anatomy.lag_s = a.number_or("anatomy-lag-s", ch.anatomy.lag_s, -2.0, 2.0);
}

void print_synth_report(const sim::SynthConfig& c, const sim::SynthReport& r, const std::string& out) {
    std::printf("synth: %s preset%s, %d projections -> %s\n", c.preset.c_str(),
                c.variant == "none" ? "" : (", variant " + c.variant).c_str(), c.projections, out.c_str());
    std::printf("synth: tumour centroid (%.1f, %.1f, %.1f) mm, %.2f cm3; isocentre (%.1f, %.1f, %.1f) mm\n",
                r.tumor_centroid_mm.x, r.tumor_centroid_mm.y, r.tumor_centroid_mm.z, r.tumor_volume_mm3 / 1000.0,
                r.isocenter_mm.x, r.isocenter_mm.y, r.isocenter_mm.z);
    if (c.changes.tumor_change)
        std::printf("synth: true tumour centroid (%.1f, %.1f, %.1f) mm, %.2f cm3 (%+.1f %%)\n", r.true_tumor_centroid_mm.x,
                    r.true_tumor_centroid_mm.y, r.true_tumor_centroid_mm.z, r.true_tumor_volume_mm3 / 1000.0,
                    100.0 * (r.true_tumor_volume_mm3 / r.tumor_volume_mm3 - 1.0));
    if (c.changes.setup_error)
        std::printf("synth: setup error shift (%.2f, %.2f, %.2f) mm, rotation (%.2f, %.2f, %.2f) deg (truth.json)\n",
                    r.setup.shift_mm.x, r.setup.shift_mm.y, r.setup.shift_mm.z, r.setup.rotation_deg.x,
                    r.setup.rotation_deg.y, r.setup.rotation_deg.z);
    if (c.changes.anatomy_motion) std::printf("synth: breathing anatomy in %d phase volumes\n", r.phase_volumes);
    std::printf("synth: phantom %.1f s, projections %.1f s, total %.1f s\n", r.phantom_s, r.projections_s, r.total_s);
}

}  // namespace

int cmd_synth(const CommandArgs& argv) {
    const Args a(argv,
                 {"out", "preset", "variant", "seed", "tumor-diameter-mm", "tumor-lobe", "tumor-center-mm",
                  "amplitude-si-mm", "amplitude-ap-mm", "amplitude-lr-mm", "period-s", "drift-mm-per-min", "trace",
                  "photons", "spr", "blur-px", "bone-scale", "projections", "arc-deg", "start-deg", "duration-s",
                  "detector-offset-mm", "isocenter-mm", "setup-shift-mm", "setup-rotation-deg",
                  "tumor-volume-change", "heartbeat-mm", "diaphragm-gain", "anatomy-lag-s"},
                 {"no-noise", "no-motion", "preview", "ct-rescan", "setup-error", "anatomy-motion", "tumor-change"});
    const std::string out = a.str("out");
    if (out.empty()) throw UsageError("option --out: empty folder name");
    sim::SynthConfig c = sim::preset_config(a.str_or("preset", "clinical"));
    sim::apply_variant(c, a.str_or("variant", "none"));
    c.seed = std::uint64_t(a.int_or("seed", 1, 0, 2147483647));
    apply_tumor_and_breathing(a, c);
    apply_acquisition(a, c);
    c.preview = a.flag("preview");
    apply_patient_changes(a, c.changes);

    // The projections' progress (the phantom is built before the first one).
    std::optional<Progress> bar;
    const sim::SynthReport r = sim::run_synth(c, out, [&](int done, int total) {
        if (!bar) bar.emplace("synth", std::size_t(std::max(total, 0)), false);
        bar->update(std::size_t(std::max(done, 0)));
    });
    bar.reset();
    print_synth_report(c, r, out);
    return 0;
}

}  // namespace lt
