// `lungtrack track` end to end on the small synthetic preset (the CI accuracy check), and its
// refusal of mismatched or unreadable inputs (exit status 2, nothing written).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "support/test_support.h"
#include "tracking/motion3d_cli_check.h"

namespace lt {
namespace {

namespace fs = std::filesystem;

// One small phantom per test process (synth takes a few seconds), in a folder of its own:
// ctest runs the tests of this file as parallel processes, and a shared folder can be emptied
// by one while another reads it (GlBackendAgreesWithCpuWithinQuarterPixel failed once so under -j2).
const std::string& small_phantom() {
    static const std::string dir = [] {
        const std::string d = test::scratch_dir("track_cli_small_" + std::to_string(getpid()));
        const test::RunResult r = test::run_lungtrack("synth --preset small --out " + d);
        if (r.exit_status != 0) ADD_FAILURE() << "synth failed: " << r.output;
        return d;
    }();
    return dir;
}

std::string inputs(const std::string& d) {
    return "--ct " + d + "/ct.mha --tumor " + d + "/tumor.mha --geometry " + d + "/geometry.json";
}

std::string read_text(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

TEST(TrackCli, SmallPresetIsTrackedToTheSuccessTarget) {
    const std::string& d = small_phantom();
    const std::string out = test::scratch_dir("track_cli_small_out");
    const test::RunResult r =
        test::run_lungtrack("track " + inputs(d) + " --groundtruth " + d + "/groundtruth.csv --out " + out + " --report");
    ASSERT_EQ(r.exit_status, 0) << r.output;

    const nlohmann::json s = nlohmann::json::parse(read_text(out + "/summary.json"));
    EXPECT_EQ(s["projections"].get<int>(), 72);
    const auto& gt = s["groundtruth"];
    const double within2 = gt["within_2mm"].get<double>(), median = gt["median_mm"].get<double>();
    // Issue #4's success target: >= 99% within 2 mm at the isocentre, median <= 0.5 mm. The
    // small preset (1.04 mm pixels at the isocentre, 2.4x2.4x2.5 mm CT) measured 100% within
    // 2 mm, median 0.33 mm, max 0.92 mm on this seed, and 100%, median 0.29-0.37 mm on seeds 2-4
    // (docs/benchmarks.md "### small preset").
    if (!(within2 >= 0.99)) ADD_FAILURE() << "within 2 mm: " << within2;
    if (!(median <= 0.5)) ADD_FAILURE() << "median error " << median << " mm";
    EXPECT_LE(gt["within_1mm"].get<double>(), within2);
    EXPECT_EQ(gt["misses"].size(), std::size_t(std::lround((1.0 - within2) * 72)));

    // track.csv: the DESIGN.md columns first, one row per projection.
    std::istringstream csv(read_text(out + "/track.csv"));
    std::string header, line;
    std::getline(csv, header);
    EXPECT_EQ(header.rfind("index,angle_deg,u_px,v_px,cc_first,cc_second,status,first_x,first_y,first_w,first_h,"
                           "second_x,second_y,second_w,second_h,",
                           0),
              0u)
        << header;
    int rows = 0;
    while (std::getline(csv, line)) ++rows;
    EXPECT_EQ(rows, 72);
    EXPECT_TRUE(fs::is_regular_file(out + "/report/trajectory.png"));
    EXPECT_GT(fs::file_size(out + "/report/trajectory.png"), 1000u);
    test::check_motion3d_outputs(out);  // trajectory3d.csv and the summary's motion3d block
}

// u_px, v_px of every row of a track.csv.
std::vector<std::pair<double, double>> tracked_positions(const std::string& csv_path) {
    std::istringstream csv(read_text(csv_path));
    std::string line;
    std::getline(csv, line);
    std::vector<std::pair<double, double>> out;
    while (std::getline(csv, line)) {
        std::stringstream ss(line);
        std::string index, angle, u, v;
        std::getline(ss, index, ',');
        std::getline(ss, angle, ',');
        std::getline(ss, u, ',');
        std::getline(ss, v, ',');
        out.emplace_back(std::stod(u), std::stod(v));
    }
    return out;
}

// The same tracker on the GL backend (llvmpipe here) lands where the CPU reference does.
TEST(TrackCli, GlBackendAgreesWithCpuWithinQuarterPixel) {
    const std::string& d = small_phantom();
    const std::string out_cpu = test::scratch_dir("track_cli_cpu"), out_gl = test::scratch_dir("track_cli_gl");
    const std::string common = "track " + inputs(d) + " --max-projections 16 --drr-method exact --quiet --out ";
    const test::RunResult rc = test::run_lungtrack(common + out_cpu);
    ASSERT_EQ(rc.exit_status, 0) << rc.output;
    const test::RunResult rg = test::run_lungtrack(common + out_gl + " --backend gl");
    ASSERT_EQ(rg.exit_status, 0) << rg.output;
    const auto cpu = tracked_positions(out_cpu + "/track.csv"), gl = tracked_positions(out_gl + "/track.csv");
    ASSERT_EQ(cpu.size(), 16u);
    ASSERT_EQ(gl.size(), cpu.size());
    for (std::size_t i = 0; i < cpu.size(); ++i) {
        const double du = gl[i].first - cpu[i].first, dv = gl[i].second - cpu[i].second;
        if (!(std::hypot(du, dv) < 0.25)) ADD_FAILURE() << "projection " << i << ": GL differs by " << du << ", " << dv;
    }
    const nlohmann::json s = nlohmann::json::parse(read_text(out_gl + "/summary.json"));
    EXPECT_EQ(s["backend"].get<std::string>().rfind("gl", 0), 0u) << s["backend"];
}

// Issue #12 / #18's CI guard on the realistic variant (planning CT another scan, setup error,
// breathing anatomy, changed tumour) of the small preset, two seeds. The tracker does not hold
// the #12 target there yet (docs/benchmarks.md "## Realistic phantom: tracker knobs"): these
// levels are what it measured (seed 1: 51% within 2 mm, seed 2: 75%; the largest error of a
// trusted frame 5.6 and 3.3 mm; ok frames within 2 mm 58% and 85%) less a margin, so a change
// that loses ground, or trusts a far-off frame, fails here.
struct RealisticLevel {
    int seed;
    double within2_min, ok_within2_min;
    bool breathing_reference = true;  // false: --breathing-reference off
    std::string synth_args = "", track_args = "";
    bool turned_down = false;         // the scan as a scanner turning downwards writes it (below)
};

// The scan in `d` as a gantry turning the other way writes it, in `to`: the frames last to first,
// the clock running from the last frame, angles in [0, 360) (so an arc that passed 360 wraps past
// 0 going down), the truth renumbered with them. The frames stay where they are.
void write_turned_down(const std::string& d, const std::string& to) {
    const CbctGeometry g = read_geometry_json(d + "/geometry.json");
    const std::vector<GroundTruthRow> truth = read_groundtruth_csv(d + "/groundtruth.csv");
    ASSERT_EQ(truth.size(), g.projections.size());
    CbctGeometry down = g;
    const std::size_t n = g.projections.size();
    const double t_end = g.projections.back().time_s;
    std::ostringstream csv;
    csv.precision(17);
    csv << "index,angle_deg,time_s,u_px,v_px,x_mm,y_mm,z_mm,dx_mm,dy_mm,dz_mm\n";
    for (std::size_t k = 0; k < n; ++k) {
        ProjectionEntry& e = down.projections[k];
        e = g.projections[n - 1 - k];
        e.file = (std::filesystem::path(d) / e.file).string();
        e.angle_deg = std::fmod(e.angle_deg, 360.0);
        e.time_s = t_end - e.time_s;
        const GroundTruthRow& t = truth[n - 1 - k];
        csv << k << ',' << e.angle_deg << ',' << e.time_s << ',' << t.u_px << ',' << t.v_px << ',' << t.tumor_mm.x << ','
            << t.tumor_mm.y << ',' << t.tumor_mm.z << ',' << t.displacement_mm.x << ',' << t.displacement_mm.y << ','
            << t.displacement_mm.z << '\n';
    }
    int wraps = 0;  // steps upwards: the one past 0 degrees
    for (std::size_t k = 1; k < n; ++k) wraps += down.projections[k].angle_deg > down.projections[k - 1].angle_deg;
    ASSERT_EQ(wraps, 1) << "the arc does not pass 0 degrees going down";
    std::filesystem::create_directories(to);
    write_geometry_json(to + "/geometry.json", down);
    std::ofstream(to + "/groundtruth.csv") << csv.str();
    for (const char* f : {"ct.mha", "tumor.mha"}) std::filesystem::copy_file(d + "/" + f, to + "/" + f);
}

void expect_realistic_level(const RealisticLevel& lv) {
    const std::string made = test::scratch_dir("track_cli_realistic_" + std::to_string(lv.seed) + "_" + std::to_string(getpid()) +
                                               (lv.turned_down ? "_down" : ""));
    const test::RunResult s = test::run_lungtrack("synth --preset small --variant realistic --seed " + std::to_string(lv.seed) +
                                                  " " + lv.synth_args + " --out " + made);
    ASSERT_EQ(s.exit_status, 0) << s.output;
    const std::string d = lv.turned_down ? made + "/down" : made;
    if (lv.turned_down) {
        ASSERT_NO_FATAL_FAILURE(write_turned_down(made, d));
    }
    const std::string out = d + "/track";
    const test::RunResult r = test::run_lungtrack("track " + inputs(d) + " --groundtruth " + d + "/groundtruth.csv --quiet --out " +
                                                  out + (lv.breathing_reference ? "" : " --breathing-reference off") + " " +
                                                  lv.track_args);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    const nlohmann::json sum = nlohmann::json::parse(read_text(out + "/summary.json"));
    EXPECT_EQ(sum["options"]["breathing_reference"].get<bool>(), lv.breathing_reference);
    const double within2 = sum["groundtruth"]["within_2mm"].get<double>();
    if (!(within2 >= lv.within2_min)) ADD_FAILURE() << "seed " << lv.seed << ": within 2 mm " << within2;
    // Honest status: the trusted frames (ok, recovered) are never far off, and most ok ones are right.
    std::istringstream csv(read_text(out + "/track.csv"));
    std::string line;
    std::getline(csv, line);
    int ok = 0, ok_within2 = 0, no_position = 0;
    double worst_trusted = 0.0;
    while (std::getline(csv, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
        ASSERT_GE(f.size(), 34u) << line;
        const std::string& status = f[6];
        const double e = f.back() == "inf" ? INFINITY : std::stod(f.back());
        no_position += f[2] == "nan" || f[3] == "nan";
        if (status == "ok" || status == "recovered") worst_trusted = std::max(worst_trusted, std::isfinite(e) ? e : 1e9);
        if (status == "ok") {
            ++ok;
            ok_within2 += e <= 2.0;
        }
    }
    if (!(worst_trusted <= 10.0)) ADD_FAILURE() << "seed " << lv.seed << ": a trusted frame is " << worst_trusted << " mm off";
    ASSERT_GT(ok, 0);
    if (!(double(ok_within2) / ok >= lv.ok_within2_min))
        ADD_FAILURE() << "seed " << lv.seed << ": ok frames within 2 mm " << ok_within2 << "/" << ok;
    EXPECT_EQ(sum["status_counts"].value("ok", 0), ok);
    EXPECT_EQ(sum["frames_without_position"].get<int>(), no_position);
}

// Measured with the setup registration and the breathing reference (the defaults): 86.1 % and
// 84.7 % within 2 mm (docs/benchmarks.md "A tumour-free reference that follows the breathing");
// with the static reference 77.8 % and 73.6 %, 87.8 % and 88.5 % of the ok frames within 2 mm
// ("Setup registration"), which --breathing-reference off must still give.
TEST(TrackCli, RealisticSmallSeed1HoldsItsMeasuredLevel) { expect_realistic_level({1, 0.80, 0.80}); }
TEST(TrackCli, RealisticSmallSeed2HoldsItsMeasuredLevel) { expect_realistic_level({2, 0.78, 0.80}); }
TEST(TrackCli, RealisticSmallSeed1WithTheStaticReferenceHoldsItsLevel) { expect_realistic_level({1, 0.72, 0.80, false}); }

// The awkward scan (docs/benchmarks.md "Session 9"): an offset detector (40 mm, the tumour 25 px
// from the left edge of 128), the gantry turning downwards and wrapping past 0 degrees, at window
// scale 3, where the matching window is larger than the second search's region and the anatomy
// shift is the region's own (TrackerOptions::local_anatomy). Measured 64 of 72 within 2 mm (the
// same scan turning upwards: 62), every ok frame within 2 mm, before session 9's tracker changes.
TEST(TrackCli, RealisticSmallSeed1TurningDownPastZeroOnAnOffsetDetectorHoldsItsLevel) {
    expect_realistic_level({1, 0.80, 0.95, true, "--start-deg 300 --detector-offset-mm 40,0", "--window-scale 3", true});
}

// A pure setup rotation (1.5 deg about each axis) cost 18-22 % of the frames before the setup
// registration (docs/benchmarks.md "Pure setup errors"): registered, it is tracked as the plain
// series is, and summary.json says which pose was applied (the truth's, not its inverse).
TEST(TrackCli, ASetupRotationIsRegisteredAndTrackedWithinTwoMillimetres) {
    const std::string d = test::scratch_dir("track_cli_rotation_" + std::to_string(getpid()));
    const test::RunResult s = test::run_lungtrack("synth --preset small --seed 1 --setup-rotation-deg 1.5,-1.5,1.5 --out " + d);
    ASSERT_EQ(s.exit_status, 0) << s.output;
    const std::string out = d + "/track";
    const test::RunResult r = test::run_lungtrack("track " + inputs(d) + " --groundtruth " + d + "/groundtruth.csv --quiet --out " + out);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("setup pose: "), std::string::npos) << r.output;
    const nlohmann::json sum = nlohmann::json::parse(read_text(out + "/summary.json"));
    const double within2 = sum["groundtruth"]["within_2mm"].get<double>();
    EXPECT_TRUE(within2 >= 0.98) << within2;
    const nlohmann::json& pose = sum["setup_pose"];
    EXPECT_EQ(pose["mode"], "auto");
    EXPECT_TRUE(pose["applied"].get<bool>());
    const double want[3] = {1.5, -1.5, 1.5};
    for (int a = 0; a < 3; ++a) {
        EXPECT_TRUE(std::abs(pose["rotation_deg"][a].get<double>() - want[a]) < 0.15) << pose.dump();
        EXPECT_TRUE(std::abs(pose["shift_mm"][a].get<double>()) < 0.3) << pose.dump();
    }
    EXPECT_TRUE(pose["cost_after"].get<double>() < pose["cost_before"].get<double>());
    EXPECT_EQ(pose["frames_used"].get<int>(), 12);
    // Off trusts geometry.json: the plan's pose, and the summary says so.
    const test::RunResult off = test::run_lungtrack("track " + inputs(d) + " --quiet --register-pose off --max-projections 2 --out " + out + "_off");
    ASSERT_EQ(off.exit_status, 0) << off.output;
    const nlohmann::json so = nlohmann::json::parse(read_text(out + "_off/summary.json"));
    EXPECT_EQ(so["setup_pose"]["mode"], "off");
    EXPECT_FALSE(so["setup_pose"]["applied"].get<bool>());
}

TEST(TrackCli, MismatchedOrUnreadableInputsExitTwoAndWriteNothing) {
    const std::string& d = small_phantom();
    const std::string bad = test::scratch_dir("track_cli_bad");
    // a label on another grid
    VolumeU8 other(GridGeometry{{10, 10, 10}, glm::dvec3(0.0), glm::dvec3(1.0), glm::dmat3(1.0)}, 1);
    write_metaimage(bad + "/other_label.mha", other, false);
    // ground truth with a row missing
    {
        std::istringstream gt(read_text(d + "/groundtruth.csv"));
        std::ofstream cut(bad + "/short_gt.csv");
        std::string line;
        for (int i = 0; std::getline(gt, line) && i < 40; ++i) cut << line << '\n';
    }
    std::ofstream(bad + "/garbage.mha") << "ObjectType = Image\nNDims = 3\nDimSize = 1 2\n";

    const std::string out = bad + "/out";
    const std::string g = " --geometry " + d + "/geometry.json --out " + out;
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--ct " + d + "/missing.mha --tumor " + d + "/tumor.mha" + g, "missing.mha"},
        {"--ct " + bad + "/garbage.mha --tumor " + d + "/tumor.mha" + g, "garbage.mha"},
        {"--ct " + d + "/ct.mha --tumor " + bad + "/other_label.mha" + g, "other_label.mha"},
        {inputs(d) + " --out " + out + " --groundtruth " + bad + "/short_gt.csv", "short_gt.csv"},
        {inputs(d) + " --out " + out + " --backend gl --ncc opencv", "opencv"},
        {inputs(d) + " --out " + out + " --drr-method slices", "slices"},
        {inputs(d) + " --out " + out + " --window-scale 0.5", "window-scale"},
        {inputs(d) + " --out " + out + " --intensification nope", "nope"},
        {inputs(d) + " --out " + out + " --frobnicate 1", "frobnicate"},
        {inputs(d) + " --out " + out + " --register-pose maybe", "register-pose"},
        {inputs(d) + " --out " + out + " --register-pose on --max-projections 2", "register-pose on"},
        {"--ct " + d + "/ct.mha --out " + out, "--tumor"},
    };
    for (const auto& [args, named] : cases) {
        const test::RunResult r = test::run_lungtrack("track " + args);
        EXPECT_EQ(r.exit_status, 2) << args << "\n" << r.output;
        EXPECT_NE(r.output.find(named), std::string::npos) << "message should name '" << named << "': " << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "one line: " << r.output;
        EXPECT_FALSE(fs::exists(out + "/track.csv")) << args;
    }
}

}  // namespace
}  // namespace lt
