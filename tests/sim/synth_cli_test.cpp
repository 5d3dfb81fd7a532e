// `lungtrack synth` end to end on the small preset: files, determinism, ground truth
// against independent geometry, motion from traces, alignment with the reference DRR,
// and clear errors for bad options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "renderer/attenuation.h"
#include "renderer/drr_cpu.h"
#include "sim/detector_physics.h"
#include "sim/setup_error.h"
#include "support/test_support.h"

using namespace lt;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// One small series per option set, shared by the tests that only read it.
std::string synth(const std::string& name, const std::string& options) {
    const std::string dir = lt::test::scratch_dir(name);
    const auto r = lt::test::run_lungtrack("synth --preset small --out " + dir + " " + options);
    EXPECT_EQ(r.exit_status, 0) << r.output;
    return dir;
}

double ncc(const ImageF& a, const ImageF& b, int dx, int dy, int margin) {
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, n = 0;
    for (int y = margin; y < a.height - margin; ++y)
        for (int x = margin; x < a.width - margin; ++x) {
            const double u = a.at(x, y), v = b.at(x + dx, y + dy);
            sa += u, sb += v, saa += u * u, sbb += v * v, sab += u * v, n += 1;
        }
    const double cov = sab / n - sa / n * sb / n;
    return cov / std::sqrt((saa / n - sa / n * sa / n) * (sbb / n - sb / n * sb / n));
}

}  // namespace

TEST(SynthCli, WritesAConsistentSeries) {
    const std::string dir = synth("synth_basic", "--projections 24");
    const CbctGeometry g = read_geometry_json(dir + "/geometry.json");
    ASSERT_EQ(g.projections.size(), 24u);
    EXPECT_EQ(g.detector.cols, 128);
    EXPECT_DOUBLE_EQ(g.detector.pixel_u_mm, 1.6);
    EXPECT_NEAR(g.projections[12].angle_deg, 180.0, 1e-9);
    EXPECT_NEAR(g.projections[12].time_s, 60.0, 1e-9);
    const VolumeF ct = read_ct_hu(dir + "/ct.mha");
    EXPECT_EQ(ct.grid.size[0], 192);
    EXPECT_EQ(ct.grid.size[2], 80);
    const VolumeU8 label = read_label(dir + "/tumor.mha", ct.grid);
    int n = 0;
    for (auto v : label.voxels) n += v != 0;
    EXPECT_GT(n, 20);
    const auto gt = read_groundtruth_csv(dir + "/groundtruth.csv");
    ASSERT_EQ(gt.size(), 24u);
    const ImageF p = load_projection(g, 5);
    EXPECT_EQ(p.width, 128);
    float mx = 0;
    for (float v : p.px) {
        ASSERT_TRUE(std::isfinite(v));
        mx = std::max(mx, v);
    }
    EXPECT_GT(mx, 2.0f);  // through the body
    // Motion: the default breathing moves the tumour by several mm SI.
    double zmin = 0, zmax = -1e9;
    for (const auto& r : gt) zmin = std::min(zmin, r.displacement_mm.z), zmax = std::max(zmax, r.displacement_mm.z);
    EXPECT_GT(zmax - zmin, 4.0);
}

// The small preset is a small-field CBCT (issue #4): ~1 mm pixels at the isocentre, the
// isocentre at the tumour, the tumour's whole shadow well inside the field at every angle
// through the breathing, and a CT that covers every ray reaching the detector (a ray that
// left the grid through its z faces inside the body would miss anatomy).
TEST(SynthCli, SmallPresetHoldsTheTumourInItsFieldAndItsCtCoversEveryRay) {
    const std::string dir = synth("synth_small_field", "");
    const CbctGeometry g = read_geometry_json(dir + "/geometry.json");
    ASSERT_EQ(g.projections.size(), 72u);
    const double iso_px_mm = g.detector.pixel_u_mm * g.iso_scale();
    if (!(iso_px_mm > 0.5 && iso_px_mm < 1.1)) ADD_FAILURE() << "pixel at the isocentre " << iso_px_mm << " mm";
    const VolumeF ct = read_ct_hu(dir + "/ct.mha");
    const VolumeU8 label = read_label(dir + "/tumor.mha", ct.grid);
    glm::dvec3 lo(1e30), hi(-1e30), sum(0.0);
    double n = 0;
    for (int k = 0; k < ct.grid.size[2]; ++k)
        for (int j = 0; j < ct.grid.size[1]; ++j)
            for (int i = 0; i < ct.grid.size[0]; ++i)
                if (label.at(i, j, k)) {
                    const glm::dvec3 w = ct.grid.index_to_world(glm::dvec3(i, j, k));
                    lo = glm::min(lo, w - 0.5 * ct.grid.spacing_mm);
                    hi = glm::max(hi, w + 0.5 * ct.grid.spacing_mm);
                    sum += w, n += 1;
                }
    ASSERT_GT(n, 0);
    if (!(glm::length(sum / n - g.isocenter_mm) < 3.0))
        ADD_FAILURE() << "isocentre " << glm::length(sum / n - g.isocenter_mm) << " mm from the tumour";
    const auto gt = read_groundtruth_csv(dir + "/groundtruth.csv");
    ASSERT_EQ(gt.size(), g.projections.size());
    // The grid's box (voxel faces) in x and y, and its z range.
    const glm::dvec3 g0 = ct.grid.index_to_world(glm::dvec3(-0.5)),
                     g1 = ct.grid.index_to_world(glm::dvec3(ct.grid.size[0], ct.grid.size[1], ct.grid.size[2]) - 0.5);
    double worst_margin_px = 1e30, worst_z_room_mm = 1e30;
    for (std::size_t p = 0; p < gt.size(); ++p) {
        const ViewGeometry view = ViewGeometry::make(g, p);
        // The displaced label box's shadow, at least 8 px inside every detector edge.
        for (int c = 0; c < 8; ++c) {
            const glm::dvec3 corner((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
            glm::dvec2 cr;
            ASSERT_TRUE(view.project(corner + gt[p].displacement_mm, cr)) << p;
            worst_margin_px = std::min({worst_margin_px, cr.x + 0.5, cr.y + 0.5, view.cols - 0.5 - cr.x,
                                        view.rows - 0.5 - cr.y});
        }
        // Every border pixel's ray: where it crosses the grid's x and y faces, z is inside.
        for (int k = 0; k < 4 * 128; ++k) {
            const int e = k / 128, t = k % 128;
            const double col = e == 0 ? -0.5 : e == 1 ? view.cols - 0.5 : t * (view.cols - 1) / 127.0;
            const double row = e == 2 ? -0.5 : e == 3 ? view.rows - 0.5 : t * (view.rows - 1) / 127.0;
            const glm::dvec3 a = view.source_mm, d = view.pixel_to_world(col, row) - a;
            double t0 = 0.0, t1 = 1.0;
            for (int ax = 0; ax < 2; ++ax) {
                const double ta = (g0[ax] - a[ax]) / d[ax], tb = (g1[ax] - a[ax]) / d[ax];
                t0 = std::max(t0, std::min(ta, tb));
                t1 = std::min(t1, std::max(ta, tb));
            }
            if (t1 <= t0) continue;  // misses the grid
            for (double tt : {t0, t1}) {
                const double z = a.z + tt * d.z;
                worst_z_room_mm = std::min({worst_z_room_mm, z - g0.z, g1.z - z});
            }
        }
    }
    if (!(worst_margin_px >= 8.0)) ADD_FAILURE() << "tumour shadow " << worst_margin_px << " px from a detector edge";
    if (!(worst_z_room_mm > 0.0)) ADD_FAILURE() << "a ray leaves the CT through a z face " << -worst_z_room_mm << " mm inside the xy box";
    std::printf("[ small ] pixel at isocentre %.2f mm, tumour shadow >= %.1f px inside the detector, CT z room >= %.1f mm\n",
                iso_px_mm, worst_margin_px, worst_z_room_mm);
}

TEST(SynthCli, SameSeedSameBytesOtherSeedOtherPhantom) {
    const std::string a = synth("synth_seed_a", "--projections 6 --seed 5");
    const std::string b = synth("synth_seed_b", "--projections 6 --seed 5");
    const std::string c = synth("synth_seed_c", "--projections 6 --seed 6");
    int files = 0;
    for (const auto& e : fs::recursive_directory_iterator(a)) {
        if (!e.is_regular_file()) continue;
        const fs::path rel = fs::relative(e.path(), a);
        EXPECT_EQ(slurp(e.path()), slurp(fs::path(b) / rel)) << rel;
        ++files;
    }
    EXPECT_EQ(files, 6 + 4);
    EXPECT_NE(slurp(fs::path(a) / "ct.mha"), slurp(fs::path(c) / "ct.mha"));
    EXPECT_NE(slurp(fs::path(a) / "projections/proj_0003.exr"), slurp(fs::path(c) / "projections/proj_0003.exr"));
}

TEST(SynthCli, GroundTruthIsTheProjectedTumourCentroid) {
    // Still and noise-free, and then moving: u, v equal the 3D centroid projected through the
    // geometry contract (ViewGeometry), within 0.1 px.
    // The realistic patient too: u, v are the true tumour's, projected through the real
    // (shifted, rotated) patient, x, y, z where geometry.json's frame puts it.
    for (const char* opts : {"--no-motion --no-noise", "--variant fast-breathing --detector-offset-mm 20,-8",
                             "--variant realistic"}) {
        const std::string dir = synth("synth_gt", std::string("--projections 36 --arc-deg 200 --start-deg -20 ") + opts);
        const CbctGeometry g = read_geometry_json(dir + "/geometry.json");
        const auto gt = read_groundtruth_csv(dir + "/groundtruth.csv");
        ASSERT_EQ(gt.size(), g.projections.size());
        EXPECT_NEAR(g.projections.back().angle_deg, 180.0, 1e-9);  // short scan: both ends included
        double worst = 0.0;
        for (std::size_t i = 0; i < gt.size(); ++i) {
            glm::dvec2 cr;
            ASSERT_TRUE(ViewGeometry::make(g, i).project(gt[i].tumor_mm, cr));
            worst = std::max(worst, glm::length(cr - glm::dvec2(gt[i].u_px, gt[i].v_px)));
            EXPECT_DOUBLE_EQ(gt[i].angle_deg, g.projections[i].angle_deg);
        }
        if (!(worst < 0.1)) ADD_FAILURE() << opts << ": worst " << worst << " px";
        // And the label in tumor.mha lies where the ground truth says at zero displacement.
        const VolumeF ct = read_ct_hu(dir + "/ct.mha");
        const VolumeU8 label = read_label(dir + "/tumor.mha", ct.grid);
        glm::dvec3 sum(0.0);
        double n = 0;
        for (int k = 0; k < ct.grid.size[2]; ++k)
            for (int j = 0; j < ct.grid.size[1]; ++j)
                for (int i = 0; i < ct.grid.size[0]; ++i)
                    if (label.at(i, j, k)) sum += ct.grid.index_to_world(glm::dvec3(i, j, k)), n += 1;
        const glm::dvec3 c3 = gt[0].tumor_mm - gt[0].displacement_mm;
        if (!(glm::length(sum / n - c3) < 2.0)) ADD_FAILURE() << "label centroid off by " << glm::length(sum / n - c3);
    }
}

TEST(SynthCli, TracesDriveTheTumour) {
    const std::string dir = lt::test::scratch_dir("synth_traces");
    {
        std::ofstream(dir + "/zero.csv") << "time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n200,0,0,0\n";
        std::ofstream(dir + "/ramp.csv") << "time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n120,-12,6,3\n";
    }
    const std::string still = synth("synth_still", "--projections 12 --no-motion");
    const std::string zero = synth("synth_zero", "--projections 12 --trace " + dir + "/zero.csv");
    const std::string ramp = synth("synth_ramp", "--projections 12 --trace " + dir + "/ramp.csv");
    const auto gs = read_groundtruth_csv(still + "/groundtruth.csv");
    const auto gz = read_groundtruth_csv(zero + "/groundtruth.csv");
    const auto gr = read_groundtruth_csv(ramp + "/groundtruth.csv");
    ASSERT_EQ(gz.size(), 12u);
    for (std::size_t i = 0; i < gz.size(); ++i) {
        EXPECT_EQ(gz[i].displacement_mm, glm::dvec3(0.0));
        EXPECT_EQ(gz[i].tumor_mm, gs[i].tumor_mm);
        EXPECT_NEAR(gz[i].u_px, gs[i].u_px, 1e-9);
        EXPECT_NEAR(gz[i].v_px, gs[i].v_px, 1e-9);
        const double f = gr[i].time_s / 120.0;  // linear trace: LPS (lr, ap, si)
        EXPECT_NEAR(gr[i].displacement_mm.x, 3.0 * f, 1e-9);
        EXPECT_NEAR(gr[i].displacement_mm.y, 6.0 * f, 1e-9);
        EXPECT_NEAR(gr[i].displacement_mm.z, -12.0 * f, 1e-9);
    }
    // A trace shorter than the acquisition is an input error.
    std::ofstream(dir + "/short.csv") << "time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n10,1,0,0\n";
    const auto r = lt::test::run_lungtrack("synth --preset small --projections 4 --out " + dir + "/o --trace " + dir + "/short.csv");
    EXPECT_EQ(r.exit_status, 2);
    EXPECT_NE(r.output.find("short.csv"), std::string::npos) << r.output;
}

TEST(SynthCli, ProjectionLinesUpWithTheReferenceDrr) {
    const std::string dir = synth("synth_align", "--projections 4 --no-motion");
    const CbctGeometry g = read_geometry_json(dir + "/geometry.json");
    const MuVolume mu = make_mu_volume(hu_volume_to_mu(read_ct_hu(dir + "/ct.mha")));
    // Scales in detector mm, as this test was first set on 3.2 mm pixels: a 9.6 mm high-pass,
    // shifts in steps of 3.2 mm up to 6.4 mm; and on a finer detector the one-pixel shifts too.
    const double pixel_mm = g.detector.pixel_u_mm;
    const int step = std::max(1, int(std::lround(3.2 / pixel_mm)));
    for (std::size_t i : {std::size_t(0), std::size_t(1)}) {
        // Compare edges (image minus its blur): scatter and gain residuals are smooth and
        // would otherwise dominate a whole-image correlation.
        auto high_pass = [&](ImageF a) {
            const ImageF b = sim::gaussian_blur(a, 9.6 / pixel_mm);
            for (std::size_t k = 0; k < a.px.size(); ++k) a.px[k] -= b.px[k];
            return a;
        };
        const ImageF proj = high_pass(load_projection(g, i));
        const ImageF drr = high_pass(render_drr_cpu(mu, ViewGeometry::make(g, i)));
        // Similar but not equal (physics), and best aligned at zero shift.
        const int margin = 2 * step + 2;
        const double c0 = ncc(proj, drr, 0, 0, margin);
        EXPECT_GT(c0, 0.85);
        EXPECT_LT(c0, 0.99);
        for (int dy = -2 * step; dy <= 2 * step; ++dy)
            for (int dx = -2 * step; dx <= 2 * step; ++dx) {
                if (!dx && !dy) continue;
                const double c = ncc(proj, drr, dx, dy, margin);
                if (dx % step == 0 && dy % step == 0) {
                    EXPECT_LT(c, c0 - 0.02) << dx << "," << dy;
                } else if (std::abs(dx) <= 1 && std::abs(dy) <= 1) {
                    EXPECT_LT(c, c0) << dx << "," << dy;
                }
            }
    }
}

TEST(SynthCli, BadOptionsAreClearErrors) {
    const std::string out = lt::test::scratch_dir("synth_bad") + "/o";
    const std::vector<std::pair<std::string, std::string>> cases{
        {"--preset small", "--out"},
        {"--preset huge --out " + out, "preset"},
        {"--preset small --variant windy --out " + out, "variant"},
        {"--preset small --tumor-diameter-mm 100 --out " + out, "tumor-diameter-mm"},
        {"--preset small --tumor-lobe liver --out " + out, "lobe"},
        {"--preset small --tumor-center-mm 0,45,0 --out " + out, "lung"},
        {"--preset small --tumor-center-mm 1,2 --out " + out, "tumor-center-mm"},
        {"--preset small --photons -5 --out " + out, "photons"},
        {"--preset small --photons lots --out " + out, "photons"},
        {"--preset small --projections 0 --out " + out, "projections"},
        {"--preset small --projections 2.5 --out " + out, "projections"},
        {"--preset small --arc-deg 400 --out " + out, "arc-deg"},
        {"--preset small --period-s 0 --out " + out, "period-s"},
        {"--preset small --seed -1 --out " + out, "seed"},
        {"--preset small --seed 1.5 --out " + out, "seed"},
        {"--preset small --spr nan --out " + out, "spr"},
        {"--preset small --trace /nonexistent/trace.csv --out " + out, "trace.csv"},
        {"--preset small --trace x.csv --amplitude-si-mm 5 --out " + out, "--trace"},
        {"--preset small --no-motion --amplitude-si-mm 5 --out " + out, "no-motion"},
        {"--preset small --detector-offset-mm 900,0 --out " + out, "detector-offset-mm"},
        {"--preset small --setup-shift-mm 0,30,0 --out " + out, "setup-shift-mm"},
        {"--preset small --setup-rotation-deg 0,12,0 --out " + out, "setup-rotation-deg"},
        {"--preset small --setup-rotation-deg 1,2 --out " + out, "setup-rotation-deg"},
        {"--preset small --tumor-volume-change -80 --out " + out, "tumor-volume-change"},
        {"--preset small --heartbeat-mm 40 --out " + out, "heartbeat-mm"},
        {"--preset small --ct-rescan=yes --out " + out, "ct-rescan"},
        {"--preset small --colour red --out " + out, "colour"},
        {"--preset small --no-noise=1 --out " + out, "no-noise"},
        {"--preset small --out " + std::string(LT_SOURCE_DIR) + "/CMakeLists.txt", "not a folder"},
    };
    for (const auto& [args, expect] : cases) {
        const auto r = lt::test::run_lungtrack("synth " + args);
        EXPECT_EQ(r.exit_status, 2) << args << "\n" << r.output;
        EXPECT_NE(r.output.find(expect), std::string::npos) << args << "\n" << r.output;
        EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
    }
    EXPECT_FALSE(fs::exists(out));  // nothing written for bad input
    // An output folder that cannot be made is a write failure (status 3), not bad input.
    const auto r = lt::test::run_lungtrack("synth --preset small --projections 2 --out /dev/null/x");
    EXPECT_EQ(r.exit_status, 3) << r.output;
    EXPECT_NE(r.output.find("cannot write /dev/null/x/projections: cannot create the folder"), std::string::npos) << r.output;
}

TEST(SynthCli, AnExplicitSetupShiftIsAPureShift) {
    // --setup-shift-mm alone is that shift and nothing else: no rotation from the seed (the
    // per-effect table once measured "shift only" with seed 1's random 1.7-degree rotation in
    // it). The truth is then the plain series' tumour moved by the shift, projected through
    // geometry.json's views.
    const std::string plain = synth("synth_shift_plain", "--projections 6 --no-noise");
    const std::string dir = synth("synth_shift_pure", "--projections 6 --no-noise --setup-shift-mm 4,0,0");
    const std::string truth = slurp(fs::path(dir) / "truth.json");
    EXPECT_NE(truth.find("\"shift_mm\": [4, 0, 0]"), std::string::npos) << truth;
    EXPECT_NE(truth.find("\"rotation_deg\": [0, 0, 0]"), std::string::npos) << truth;
    const std::string rot = slurp(fs::path(synth("synth_rot_pure", "--projections 2 --no-noise --setup-rotation-deg 0,1,0")) / "truth.json");
    EXPECT_NE(rot.find("\"shift_mm\": [0, 0, 0]"), std::string::npos) << rot;
    const CbctGeometry g = read_geometry_json(dir + "/geometry.json");
    const auto gt0 = read_groundtruth_csv(plain + "/groundtruth.csv"), gt1 = read_groundtruth_csv(dir + "/groundtruth.csv");
    ASSERT_EQ(gt0.size(), gt1.size());
    for (std::size_t i = 0; i < gt0.size(); ++i) {
        EXPECT_LT(glm::length(gt1[i].tumor_mm - (gt0[i].tumor_mm + glm::dvec3(4, 0, 0))), 1e-9) << i;
        glm::dvec2 cr;
        ASSERT_TRUE(ViewGeometry::make(g, i).project(gt0[i].tumor_mm + glm::dvec3(4, 0, 0), cr));
        const double err = glm::length(cr - glm::dvec2(gt1[i].u_px, gt1[i].v_px));
        if (!(err < 0.1)) ADD_FAILURE() << i << ": " << err << " px";
    }
}

TEST(SynthCli, RealisticVariantRecordsEveryChange) {
    // Each change on by its own option, with truth: the CT is another scan, the patient is
    // off the plan by what truth.json says (not geometry.json), the tumour has the asked
    // volume, the anatomy's state is in anatomy.csv; and the variant turns all of them on.
    const std::string plain = synth("synth_real_plain", "--projections 6 --no-noise");
    const std::string dir = synth("synth_real_each", "--projections 6 --no-noise --ct-rescan --setup-shift-mm 1,-2,3 "
                                                     "--setup-rotation-deg 0.5,0,-1 --tumor-volume-change 12 --anatomy-motion");
    EXPECT_EQ(slurp(fs::path(plain) / "geometry.json"), slurp(fs::path(dir) / "geometry.json"));
    EXPECT_EQ(slurp(fs::path(plain) / "tumor.mha"), slurp(fs::path(dir) / "tumor.mha"));  // the planning label
    const VolumeF ct0 = read_ct_hu(plain + "/ct.mha"), ct1 = read_ct_hu(dir + "/ct.mha");
    ASSERT_EQ(ct0.voxels.size(), ct1.voxels.size());
    double diff2 = 0.0;
    for (std::size_t q = 0; q < ct0.voxels.size(); ++q) diff2 += (ct1.voxels[q] - ct0.voxels[q]) * (ct1.voxels[q] - ct0.voxels[q]);
    EXPECT_GT(std::sqrt(diff2 / double(ct0.voxels.size())), 5.0);  // another noise realisation, kernel, calibration
    const std::string truth = slurp(fs::path(dir) / "truth.json");
    EXPECT_NE(truth.find("\"shift_mm\": [1, -2, 3]"), std::string::npos) << truth;
    EXPECT_NE(truth.find("\"rotation_deg\": [0.5, 0, -1]"), std::string::npos) << truth;
    EXPECT_NE(truth.find("\"kernel_sigma_mm\""), std::string::npos) << truth;
    const auto volume = [&](const std::string& key) {
        const std::size_t at = truth.find("\"" + key + "\": ");
        return at == std::string::npos ? 0.0 : std::stod(truth.substr(at + key.size() + 4));
    };
    EXPECT_NEAR(volume("true_volume_mm3") / volume("planned_volume_mm3"), 1.12, 0.012);
    // The tumour's truth: the true (changed) tumour's centroid, breathing as in the plain
    // series, moved into the room by the setup error; the displacement is from the plan.
    const auto vec = [&](const std::string& key) {
        const std::size_t at = truth.find("\"" + key + "\": [");
        glm::dvec3 v(1e30);
        if (at != std::string::npos)
            std::sscanf(truth.c_str() + at + key.size() + 4, "[%lf, %lf, %lf]", &v.x, &v.y, &v.z);
        return v;
    };
    const glm::dvec3 true_centroid = vec("true_centroid_mm");
    const auto gt0 = read_groundtruth_csv(plain + "/groundtruth.csv"), gt1 = read_groundtruth_csv(dir + "/groundtruth.csv");
    sim::SetupError e;
    e.isocenter_mm = read_geometry_json(dir + "/geometry.json").isocenter_mm;
    e.shift_mm = {1, -2, 3};
    e.rotation_deg = {0.5, 0, -1};
    for (std::size_t i = 0; i < gt0.size(); ++i) {
        const glm::dvec3 expect = e.to_room(true_centroid + gt0[i].displacement_mm);  // the same breathing
        EXPECT_LT(glm::length(gt1[i].tumor_mm - expect), 1e-9) << i;
        EXPECT_LT(glm::length(gt1[i].tumor_mm - gt1[i].displacement_mm - (gt0[i].tumor_mm - gt0[i].displacement_mm)), 1e-9);
    }
    std::ifstream anatomy(fs::path(dir) / "anatomy.csv");
    std::string line;
    std::getline(anatomy, line);
    EXPECT_EQ(line, "index,time_s,lung_state_mm,diaphragm_state_mm,diaphragm_dz_mm,heart_shrink_mm");
    int rows = 0;
    while (std::getline(anatomy, line)) ++rows;
    EXPECT_EQ(rows, 6);

    const std::string real = synth("synth_real_variant", "--projections 4 --variant realistic");
    const std::string t2 = slurp(fs::path(real) / "truth.json");
    for (const char* key : {"\"ct_rescan\": {", "\"setup_error\": {", "\"changed\": true", "\"anatomy_motion\": {"})
        EXPECT_NE(t2.find(key), std::string::npos) << key << "\n" << t2;
    EXPECT_FALSE(fs::exists(fs::path(plain) / "truth.json"));  // the old series are as they were
}
