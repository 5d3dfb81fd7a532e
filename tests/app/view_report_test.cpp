// `lungtrack report`: the QA export of a tracked series with the physicist's marks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <OpenImageIO/imageio.h>

#include "app/qa_report.h"
#include "app/results_inputs.h"
#include "core/geometry.h"
#include "core/sha256.h"
#include "core/volume.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "support/test_support.h"

namespace lt {
namespace {

// 6 projections of 64x48; projection 3's truth is 10 px from the tracked centroid (6.67 mm).
std::string make_results(const std::string& name) {
    const std::string dir = test::scratch_dir(name);
    VolumeF stack;
    stack.grid.size = {64, 48, 6};
    stack.voxels.assign(stack.grid.voxel_count(), 0.f);
    for (int k = 0; k < 6; ++k)
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 64; ++x) stack.at(x, y, k) = 0.01f * float(x + y);
    write_metaimage(dir + "/proj.mha", stack, MetaElementType::Float, false);
    const CbctGeometry g = test::stack_geometry(64, 48, 6, "proj.mha");
    std::vector<GroundTruthRow> truth;
    std::ostringstream csv;
    csv << test::kTrackCsvHeader;
    for (int k = 0; k < 6; ++k) {
        const ProjectionEntry& e = g.projections[std::size_t(k)];
        csv << k << "," << e.angle_deg << "," << 25 + k << ",20,0.9,0.8,ok,8,6,40,30,20,16,10,8\n";
        GroundTruthRow t;
        t.index = k;
        t.angle_deg = e.angle_deg;
        t.u_px = 25 + k + (k == 3 ? 10 : 0);
        t.v_px = 20;
        truth.push_back(t);
    }
    write_geometry_json(dir + "/geometry.json", g);
    write_groundtruth_csv(dir + "/groundtruth.csv", truth);
    std::ofstream(dir + "/track.csv") << csv.str();
    std::ofstream(dir + "/annotations.json") << R"({"misses": [{"index": 2, "note": "rib, \"shadow\""}]})";
    return dir;
}

std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Pages of a cairo PDF: one "/Type /Page" object each (the tree is "/Type /Pages").
int pdf_pages(const std::string& path) {
    const std::string pdf = slurp(path);
    int n = 0;
    for (std::size_t k = pdf.find("/Type /Page"); k != std::string::npos; k = pdf.find("/Type /Page", k + 1))
        n += pdf.compare(k, 12, "/Type /Pages") != 0;
    return n;
}

TEST(ViewReport, ExportsMarkedAndAutomaticMisses) {
    const std::string dir = make_results("view_report"), out = dir + "/qa";
    const auto r = test::run_lungtrack("report --results " + dir + " --geometry " + dir + "/geometry.json --groundtruth " +
                                       dir + "/groundtruth.csv --out " + out);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("(1 marked), 83.3% against the ground truth (1 over 2.0 mm)"), std::string::npos) << r.output;
    // marks.csv: the marked one with its note (CSV-quoted), the automatic one with its error.
    EXPECT_EQ(slurp(out + "/marks.csv"),
              "index,angle_deg,marked,automatic,error_mm,note\n"
              "2,70.0000,1,0,0.0000,\"rib, \"\"shadow\"\"\"\n"
              "3,60.0000,0,1,6.6667,\"\"\n");
    std::vector<std::string> pngs;
    for (const auto& e : std::filesystem::directory_iterator(out))
        if (e.path().extension() == ".png") pngs.push_back(e.path().filename().string());
    std::sort(pngs.begin(), pngs.end());
    EXPECT_EQ(pngs, (std::vector<std::string>{"misses_contact_sheet.png", "projection_0002.png", "projection_0003.png",
                                              "summary.png", "trajectory.png"}));
    // The summary carries the version and the input hashes as PNG text, not in pixels.
    auto in = OIIO::ImageInput::open(out + "/summary.png");
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().get_string_attribute("lungtrack:track.csv"), sha256_hex(slurp(dir + "/track.csv")));
    EXPECT_EQ(in->spec().get_string_attribute("lungtrack:annotations.json"), sha256_hex(slurp(dir + "/annotations.json")));
    EXPECT_NE(in->spec().get_string_attribute("Software").find("lungtrack"), std::string::npos);
    ASSERT_TRUE(OIIO::ImageInput::open(out + "/misses_contact_sheet.png"));
    // One PDF: cover, success, u/v against time, against angle, CCs, errors (truth given), one contact sheet.
    EXPECT_EQ(pdf_pages(out + "/report.pdf"), 7);
}

// The results remember their inputs: report --results DIR alone, a changed file is a warning,
// the 3D motion page appears with a motion3d block (hand-written here, the contract's schema).
TEST(ViewReport, ResultsRememberTheirInputs) {
    const std::string dir = make_results("view_report_remember"), out = dir + "/qa";
    auto none = test::run_lungtrack("report --results " + dir + " --out " + out);
    EXPECT_EQ(none.exit_status, 2) << none.output;
    EXPECT_NE(none.output.find("--geometry"), std::string::npos) << none.output;
    nlohmann::json s;
    s["inputs"] = describe_inputs({{"geometry", dir + "/geometry.json"}, {"groundtruth", dir + "/groundtruth.csv"}});
    EXPECT_EQ(s["inputs"]["geometry"]["sha256"], sha256_hex(slurp(dir + "/geometry.json")));
    EXPECT_TRUE(std::filesystem::path(s["inputs"]["geometry"]["path"].get<std::string>()).is_absolute());
    std::ofstream(dir + "/summary.json") << s.dump(2);
    auto r = test::run_lungtrack("report --results " + dir + " --out " + out + " --quiet");
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("(1 marked), 83.3% against the ground truth (1 over 2.0 mm)"), std::string::npos) << r.output;  // truth remembered too
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
    EXPECT_EQ(pdf_pages(out + "/report.pdf"), 7);

    // The same geometry with a trailing newline: same content for the reader, another digest.
    std::ofstream(dir + "/geometry2.json") << slurp(dir + "/geometry.json") << "\n";
    r = test::run_lungtrack("report --results " + dir + " --geometry " + dir + "/geometry2.json --out " + out + " --quiet");
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("warning: --geometry"), std::string::npos) << r.output;

    s["motion3d"] = {{"method", "hand-written"}, {"frames_used", 6}, {"time_ordered", true},
                     {"mean_mm", {1.0, 2.0, 3.0}}, {"planned_centroid_mm", {1.0, 2.0, 2.5}}, {"offset_mm", {0.0, 0.0, 0.5}},
                     {"sd_mm", {0.5, 0.6, 2.0}}, {"range_5_95_mm", {{0.2, 1.8}, {1.0, 3.0}, {0.0, 6.0}}},
                     {"correlation", {{1, 0, 0.1}, {0, 1, 0.5}, {0.1, 0.5, 1}}}, {"mean_uncertainty_mm", {0.3, 0.3, 0.2}}};
    std::ofstream(dir + "/summary.json") << s.dump(2);
    std::ofstream traj(dir + "/trajectory3d.csv");
    traj << "index,time_s,x_mm,y_mm,z_mm,sd_lr_mm,sd_ap_mm,sd_si_mm\n";
    for (int k = 0; k < 6; ++k) traj << k << "," << 0.2 * k << ",1," << 2 + 0.1 * k << "," << 3 + k << ",0.3,0.3,0.2\n";
    traj.close();
    r = test::run_lungtrack("report --results " + dir + " --out " + out + " --quiet");
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_EQ(pdf_pages(out + "/report.pdf"), 8);
    const auto rows = read_trajectory3d_csv(dir + "/trajectory3d.csv");
    ASSERT_EQ(rows.size(), 6u);
    EXPECT_DOUBLE_EQ(rows[5].z_mm, 8.0);
    // A broken trajectory3d.csv is an input error naming it.
    std::ofstream(dir + "/trajectory3d.csv") << "index,time_s,x\n";
    r = test::run_lungtrack("report --results " + dir + " --out " + dir + "/qa2 --quiet");
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_NE(r.output.find("trajectory3d.csv"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir + "/qa2"));
}

// A scan from 90° down to −270°, written modulo 360 (90 .. 0, 359 .. 91, 90): the report's
// charts run from 90 to −270, lines never cross the wrap, a gap in time or an untracked frame,
// and the legend names truth only when it is drawn.
TEST(ViewReport, WrappingDecreasingScanPlotsHonestly) {
    CbctGeometry g = test::stack_geometry(64, 48, 361, "proj.mha");
    std::vector<TrackRow> rows;
    std::vector<GroundTruthRow> truth;
    for (int k = 0; k < 361; ++k) {
        g.projections[std::size_t(k)].angle_deg = std::fmod(90.0 - k + 360.0, 360.0);
        g.projections[std::size_t(k)].time_s = 0.1 * k;
        if (k == 250) continue;  // not in track.csv: frames 249 and 251 are not neighbours
        TrackRow r;
        r.index = k;
        r.angle_deg = g.projections[std::size_t(k)].angle_deg;
        r.u_px = k == 200 ? NAN : 10.0 + 0.1 * k;
        r.v_px = k == 200 ? NAN : 20.0;
        r.status = k == 200 ? "lost" : "ok";
        r.first = RectI{0, 0, 10, 10};
        r.second = RectI{2, 2, 4, 4};
        rows.push_back(r);
        GroundTruthRow t;
        t.index = k;
        t.angle_deg = r.angle_deg;
        t.u_px = 10.0 + 0.1 * k;
        t.v_px = 20.0;
        truth.push_back(t);
    }
    for (bool with_truth : {false, true}) {
        const SeriesData data(g, rows, with_truth ? truth : std::vector<GroundTruthRow>{}, 2.0);
        const ReportSeries s = report_series(data);
        const plot::Chart c = position_chart(s, true, true);
        EXPECT_DOUBLE_EQ(c.x.from, 90.0);
        EXPECT_DOUBLE_EQ(c.x.to, -270.0);
        bool truth_drawn = false;
        for (const plot::Series& ser : c.series) {
            if (ser.name == "truth") truth_drawn = plot::drawn_points(c, ser) > 0;
            for (const plot::Run& run : plot::segment_runs(ser.x, ser.y, ser.frame, c.max_join_dx))
                for (std::size_t i = run.begin + 1; i < run.end; ++i) {
                    EXPECT_NEAR(ser.x[i] - ser.x[i - 1], -1.0, 1e-9) << ser.name << " at " << i;  // neighbours only
                    EXPECT_EQ(ser.frame[i], ser.frame[i - 1] + 1);
                }
            EXPECT_TRUE(ser.name != "untrusted (weak, no tumour)" || plot::drawn_points(c, ser) == 0);
        }
        EXPECT_EQ(truth_drawn, with_truth);
        const plot::Chart t = position_chart(s, false, false);
        EXPECT_DOUBLE_EQ(t.x.from, 0.0);
        EXPECT_NEAR(t.x.to, 36.0, 1e-9);
    }
}

TEST(ViewReport, BadInputsWriteNothing) {
    const std::string dir = make_results("view_report_bad"), out = dir + "/qa";
    std::ofstream(dir + "/annotations.json") << "{\"misses\": [{\"index\": 99}]}";
    const auto r = test::run_lungtrack("report --results " + dir + " --geometry " + dir + "/geometry.json --out " + out);
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_NE(r.output.find("annotations.json"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace lt
