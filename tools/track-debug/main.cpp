// lungtrack-track-debug DIR OUT [FRAME...]: tracks the phantom folder DIR (ct.mha, tumor.mha,
// geometry.json, groundtruth.csv) on the CPU with the default options and writes, for each
// FRAME, one PNG (OUT/fNNNN_montage.png) of the matching-window DRR, the projection where it was found,
// the intensified region and the tumour template side by side, and one line per frame to stdout
// (LT_DEBUG_FRAMES=N: the first N only; LT_OPT: options, below). A
// measurement aid for docs/benchmarks.md (not part of the test suite).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <set>
#include <string>
#include <vector>

#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "renderer/scene.h"
#include "tracking/backend_factory.h"
#include "tracking/metrics.h"
#include "tracking/pose_registration.h"
#include "tracking/tracker.h"

namespace lt {
namespace {

ImageF crop(const ImageF& src, const RectI& r) {
    ImageF out(r.w, r.h);
    for (int y = 0; y < r.h; ++y)
        for (int x = 0; x < r.w; ++x) {
            const int sx = std::clamp(r.x + x, 0, src.width - 1), sy = std::clamp(r.y + y, 0, src.height - 1);
            out.at(x, y) = src.at(sx, sy);
        }
    return out;
}

// The images side by side, each scaled to [0, 1] and magnified `k` times (one picture to look at).
ImageF montage(const std::vector<ImageF>& imgs, int k) {
    int w = 0, h = 0;
    for (const ImageF& i : imgs) w += i.width * k + 4, h = std::max(h, i.height * k);
    ImageF out(std::max(1, w), std::max(1, h));
    int x0 = 0;
    for (const ImageF& i : imgs) {
        if (i.px.empty()) continue;
        float lo = i.px[0], hi = i.px[0];
        for (float v : i.px) lo = std::min(lo, v), hi = std::max(hi, v);
        for (int y = 0; y < i.height * k; ++y)
            for (int x = 0; x < i.width * k; ++x) out.at(x0 + x, y) = (i.at(x / k, y / k) - lo) / std::max(1e-9f, hi - lo);
        x0 += i.width * k + 4;
    }
    return out;
}

// LT_OPT="name=value,...": a few TrackerOptions by name, for measurements (false: an unknown name).
bool apply_env_options(TrackerOptions& opt) {
    const char* e = std::getenv("LT_OPT");
    if (!e) return true;
    const std::string all = e;
    for (std::size_t p = 0; p < all.size();) {
        const std::size_t q = std::min(all.find(',', p), all.size());
        const std::string kv = all.substr(p, q - p);
        const std::size_t eq = kv.find('=');
        const std::string k = kv.substr(0, eq);
        const double v = eq == std::string::npos ? 0.0 : std::atof(kv.substr(eq + 1).c_str());
        if (k == "full_search_mm") opt.full_search_mm = v;
        else if (k == "anatomy_tolerance_mm") opt.anatomy_tolerance_mm = v;
        else if (k == "passes") opt.passes = int(v);
        else if (k == "search_radius_px") opt.search_radius_px = int(v);
        else if (k == "motion_margin_mm") opt.motion_margin_mm = v;
        else if (k == "window_scale") opt.window_scale = v;
        else if (k == "breathing_reference") opt.breathing_reference = v != 0.0;
        else if (k == "breathing_choose") opt.breathing_choose = v != 0.0;
        else if (k == "breathing_every_pass") opt.breathing_every_pass = v != 0.0;
        else {
            std::fprintf(stderr, "lungtrack-track-debug: unknown option %s in LT_OPT\n", k.c_str());
            return false;
        }
        p = q + 1;
    }
    return true;
}

int run(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: lungtrack-track-debug DIR OUT [FRAME...]\n");
        return 2;
    }
    const std::string d = argv[1], out = argv[2];
    std::set<std::size_t> frames;
    for (int i = 3; i < argc; ++i) frames.insert(std::size_t(std::atol(argv[i])));
    const CbctGeometry g = read_geometry_json(d + "/geometry.json");
    VolumeF ct = read_ct_hu(d + "/ct.mha");
    VolumeU8 label = read_label(d + "/tumor.mha", ct.grid);
    const std::vector<GroundTruthRow> truth = read_groundtruth_csv(d + "/groundtruth.csv");
    // The setup pose as `lungtrack track` registers it (LT_POSE=off: the plan as it is).
    const char* pose_env = std::getenv("LT_POSE");
    if (!pose_env || std::string(pose_env) != "off") {
        const PoseRegistration pr = register_setup_pose(ct, label, g, g.projections.size(),
                                                        [&](std::size_t i) { return load_projection(g, i); });
        if (pr.applied) apply_setup_pose(pr.pose, ct, label);
        std::fprintf(stderr, "pose applied %d shift %.2f %.2f %.2f rot %.2f %.2f %.2f\n", int(pr.applied),
                     pr.pose.shift_mm.x, pr.pose.shift_mm.y, pr.pose.shift_mm.z, pr.pose.rotation_deg.x,
                     pr.pose.rotation_deg.y, pr.pose.rotation_deg.z);
    }
    const Scene scene = make_scene(ct, label);
    BackendChoice choice;
    choice.drr_method = default_tracking_drr_method(ct.grid);
    auto be = make_backend(scene, choice);
    TrackerOptions opt;
    opt.keep_images = true;
    if (!apply_env_options(opt)) return 2;
    Tracker tracker(*be, scene, g, opt);
    std::size_t n = g.projections.size();
    if (const char* m = std::getenv("LT_DEBUG_FRAMES")) n = std::min(n, std::size_t(std::atol(m)));  // the first N only
    for (std::size_t i = 0; i < n; ++i) {
        const ImageF proj = load_projection(g, i);
        const TrackResult r = tracker.track(i, proj);
        const GroundTruthRow& t = truth[i];
        const double e = error_at_iso_mm(g, r.u_px, r.v_px, t.u_px, t.v_px);
        std::printf("%zu ang %.1f st %d cc1 %.3f cc2 %.3f full %d anat %.2f %.2f rel %.2f %.2f truth_rel %.2f %.2f err %.2f sp1 %.3f rej %d md %.2f amb2 %d br %.2f %.2f\n", i,
                    r.angle_deg, int(r.status), r.cc_first, r.cc_second, int(r.full_search), r.anatomy_shift_px.x,
                    r.anatomy_shift_px.y, r.tumor_shift_px.x - r.anatomy_shift_px.x, r.tumor_shift_px.y - r.anatomy_shift_px.y,
                    t.u_px - r.centroid_drr_px.x - r.anatomy_shift_px.x, t.v_px - r.centroid_drr_px.y - r.anatomy_shift_px.y, e, r.second_peak_first, int(r.rejected), r.model_distance, int(r.second_ambiguous), r.breathing_shift_px.x, r.breathing_shift_px.y);
        if (!frames.count(i)) continue;
        char pre[64];
        std::snprintf(pre, sizeof pre, "/f%04zu_", i);
        const int k = proj.width > 256 ? 2 : 4;
        // The second search's NCC map of the template over the whole intensified region.
        ImageF ncc_map;
        if (!r.intensified.px.empty() && !r.tumor_template.px.empty())
            be->search_images(r.tumor_template, r.intensified, RectI{}, 2.0, &ncc_map);
        if (!ncc_map.px.empty()) {
            int bx = 0, by = 0;
            for (int y = 0; y < ncc_map.height; ++y)
                for (int x = 0; x < ncc_map.width; ++x)
                    if (ncc_map.at(x, y) > ncc_map.at(bx, by)) bx = x, by = y;
            const double dx = t.u_px - r.u_px, dy = t.v_px - r.v_px;
            std::printf("  map %dx%d best %d,%d = %.4f; truth at %+.1f,%+.1f:", ncc_map.width, ncc_map.height, bx, by,
                        ncc_map.at(bx, by), dx, dy);
            for (int k = 0; k <= 6; ++k) {
                const int x = std::clamp(int(std::lround(bx + dx * k / 4.0)), 0, ncc_map.width - 1);
                const int y = std::clamp(int(std::lround(by + dy * k / 4.0)), 0, ncc_map.height - 1);
                std::printf(" %.3f", ncc_map.at(x, y));
            }
            std::printf("\n");
        }
        write_png_preview(out + pre + "montage.png",
                          montage({r.window_image, crop(proj, r.first), r.intensified, r.tumor_template, ncc_map}, k),
                          0.5f, 1.0f);
    }
    return 0;
}

}  // namespace
}  // namespace lt

int main(int argc, char** argv) {
    try {
        return lt::run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lungtrack-track-debug: %s\n", e.what());
        return 2;
    }
}
