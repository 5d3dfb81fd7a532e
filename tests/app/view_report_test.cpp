// `lungtrack report`: the QA export of a tracked series with the physicist's marks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <OpenImageIO/imageio.h>

#include "core/geometry.h"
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

std::string fnv1a64_hex(const std::string& bytes) {
    unsigned long long h = 14695981039346656037ull;
    for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
    char b[32];
    std::snprintf(b, sizeof b, "fnv1a64:%016llx", h);
    return b;
}

TEST(ViewReport, ExportsMarkedAndAutomaticMisses) {
    const std::string dir = make_results("view_report"), out = dir + "/qa";
    const auto r = test::run_lungtrack("report --results " + dir + " --geometry " + dir + "/geometry.json --groundtruth " +
                                       dir + "/groundtruth.csv --out " + out);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("1 marked / 1 automatic"), std::string::npos) << r.output;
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
    EXPECT_EQ(in->spec().get_string_attribute("lungtrack:track.csv"), fnv1a64_hex(slurp(dir + "/track.csv")));
    EXPECT_EQ(in->spec().get_string_attribute("lungtrack:annotations.json"), fnv1a64_hex(slurp(dir + "/annotations.json")));
    EXPECT_NE(in->spec().get_string_attribute("Software").find("lungtrack"), std::string::npos);
    // Two tiles side by side: 2 x (192 + 4) + 4 wide.
    auto sheet = OIIO::ImageInput::open(out + "/misses_contact_sheet.png");
    ASSERT_TRUE(sheet);
    EXPECT_EQ(sheet->spec().width, 396);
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
