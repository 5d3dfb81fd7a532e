// geometry.json: the DESIGN.md example parses, the writer round-trips, and every broken
// variant is a one-line InputError naming the file.
#include "io/geometry_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "support/test_support.h"

using namespace lt;

namespace {

void write_file(const std::string& path, const std::string& s) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << s;
}

// The example of DESIGN.md, with placeholders to break one thing at a time.
std::string doc(const std::string& top_extra = "", const std::string& det_extra = "", const std::string& proj_extra = "",
                const std::string& values = R"("values": "line_integral",)") {
    return R"({
  "format": "lungtrack-geometry", "version": 1,
  "sad_mm": 1000.0, "sid_mm": 1536.0,
  "detector": {"cols": 512, "rows": 384, "pixel_mm": [0.8, 0.6])" + det_extra + R"(},
  "isocenter_mm": [1.5, -2.0, 3.25],
  )" + values + top_extra + R"(
  "projections": [
    {"file": "projections/proj_0000.exr", "angle_deg": 90.0, "time_s": 0.0)" + proj_extra + R"(},
    {"file": "projections.mha", "index_in_file": 1, "angle_deg": 89.45, "time_s": 0.18,
     "offset_mm": [0.5, -1.5]}
  ]
})";
}

void expect_bad(const std::string& dir, const std::string& name, const std::string& text, const std::string& problem) {
    const std::string path = dir + "/" + name;
    write_file(path, text);
    try {
        read_geometry_json(path);
        ADD_FAILURE() << name << ": expected InputError containing '" << problem << "'";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(path), std::string::npos) << what;
        EXPECT_NE(what.find(problem), std::string::npos) << name << ": " << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
}

}  // namespace

TEST(GeometryJson, DesignExampleParses) {
    const std::string dir = test::scratch_dir("gj_good");
    write_file(dir + "/geometry.json", doc());
    CbctGeometry g = read_geometry_json(dir + "/geometry.json");
    EXPECT_EQ(g.sad_mm, 1000.0);
    EXPECT_EQ(g.sid_mm, 1536.0);
    EXPECT_EQ(g.detector.cols, 512);
    EXPECT_EQ(g.detector.rows, 384);
    EXPECT_EQ(g.detector.pixel_u_mm, 0.8);
    EXPECT_EQ(g.detector.pixel_v_mm, 0.6);
    EXPECT_EQ(g.isocenter_mm, glm::dvec3(1.5, -2.0, 3.25));
    EXPECT_EQ(g.values, ProjectionValues::LineIntegral);
    ASSERT_EQ(g.projections.size(), 2u);
    EXPECT_EQ(g.projections[0].file, "projections/proj_0000.exr");
    EXPECT_EQ(g.projections[0].index_in_file, -1);
    EXPECT_EQ(g.projections[0].offset_mm, glm::dvec2(0.0));
    EXPECT_EQ(g.projections[1].index_in_file, 1);
    EXPECT_EQ(g.projections[1].angle_deg, 89.45);
    EXPECT_EQ(g.projections[1].time_s, 0.18);
    EXPECT_EQ(g.projections[1].offset_mm, glm::dvec2(0.5, -1.5));
    EXPECT_EQ(std::filesystem::path(g.base_dir), std::filesystem::path(dir));

    // time_s is optional (default 0); intensity with i0.
    write_file(dir + "/g2.json",
               R"({"format":"lungtrack-geometry","version":1,"sad_mm":1000,"sid_mm":1500,
                   "detector":{"cols":4,"rows":2,"pixel_mm":[1,1]},"isocenter_mm":[0,0,0],
                   "values":"intensity","i0":65535,"projections":[{"file":"a.tif","angle_deg":-180}]})");
    CbctGeometry g2 = read_geometry_json(dir + "/g2.json");
    EXPECT_EQ(g2.values, ProjectionValues::Intensity);
    EXPECT_EQ(g2.i0, 65535.0);
    EXPECT_EQ(g2.projections[0].time_s, 0.0);
    EXPECT_EQ(g2.projections[0].angle_deg, -180.0);
}

TEST(GeometryJson, WriterRoundTrips) {
    const std::string dir = test::scratch_dir("gj_write");
    CbctGeometry g;
    g.sad_mm = 987.654321;
    g.sid_mm = 1500.125;
    g.detector = {300, 200, 0.388, 0.776};
    g.isocenter_mm = {0.1, 0.2, -0.3};
    g.values = ProjectionValues::Intensity;
    g.i0 = 12345.5;
    for (int i = 0; i < 5; ++i) {
        ProjectionEntry e;
        e.file = "stack.mha";
        e.index_in_file = i;
        e.angle_deg = -180.0 + 0.1 * i;
        e.time_s = 1.0 / 3.0 * i;
        e.offset_mm = {0.01 * i, -0.02 * i};
        g.projections.push_back(e);
    }
    CbctGeometry nan = g;
    nan.projections[3].angle_deg = std::nan("");
    EXPECT_THROW(write_geometry_json(dir + "/nan.json", nan), std::invalid_argument);
    EXPECT_FALSE(std::filesystem::exists(dir + "/nan.json"));
    g.projections[2].index_in_file = -1;
    g.projections[2].file = "p2.exr";
    write_geometry_json(dir + "/out.json", g);
    CbctGeometry b = read_geometry_json(dir + "/out.json");
    EXPECT_EQ(b.sad_mm, g.sad_mm);
    EXPECT_EQ(b.sid_mm, g.sid_mm);
    EXPECT_EQ(b.detector.cols, 300);
    EXPECT_EQ(b.detector.rows, 200);
    EXPECT_EQ(b.detector.pixel_u_mm, 0.388);
    EXPECT_EQ(b.detector.pixel_v_mm, 0.776);
    EXPECT_EQ(b.isocenter_mm, g.isocenter_mm);
    EXPECT_EQ(b.values, ProjectionValues::Intensity);
    EXPECT_EQ(b.i0, g.i0);
    ASSERT_EQ(b.projections.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) {
        EXPECT_EQ(b.projections[i].file, g.projections[i].file);
        EXPECT_EQ(b.projections[i].index_in_file, g.projections[i].index_in_file);
        EXPECT_EQ(b.projections[i].angle_deg, g.projections[i].angle_deg);
        EXPECT_EQ(b.projections[i].time_s, g.projections[i].time_s);
        EXPECT_EQ(b.projections[i].offset_mm, g.projections[i].offset_mm);
    }
}

TEST(GeometryJson, BadFiles) {
    const std::string dir = test::scratch_dir("gj_bad");
    try {
        read_geometry_json(dir + "/missing.json");
        ADD_FAILURE() << "missing file accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("missing.json"), std::string::npos);
    }
    expect_bad(dir, "syntax.json", doc().substr(0, 100), "not valid JSON");
    expect_bad(dir, "empty.json", "", "not valid JSON");
    expect_bad(dir, "dupkey.json", doc(R"( "sad_mm": 900.0,)"), "duplicate key \"sad_mm\"");
    expect_bad(dir, "array.json", "[1, 2]", "expected an object");
    expect_bad(dir, "unknown_top.json", doc(R"( "colour": "red",)"), "unknown key \"colour\"");
    expect_bad(dir, "unknown_det.json", doc("", R"(, "binning": 2)"), "detector: unknown key \"binning\"");
    expect_bad(dir, "unknown_proj.json", doc("", "", R"(, "dose": 1)"), "projections[0]: unknown key \"dose\"");
    std::string no_sad = doc();
    no_sad.replace(no_sad.find(R"("sad_mm": 1000.0,)"), 17, "");
    expect_bad(dir, "no_sad.json", no_sad, "missing field \"sad_mm\"");
    std::string no_angle = doc();
    no_angle.replace(no_angle.find(R"("angle_deg": 90.0,)"), 18, "");
    expect_bad(dir, "no_angle.json", no_angle, "projections[0]: missing field \"angle_deg\"");
    std::string no_file = doc();
    no_file.replace(no_file.find(R"("file": "projections/proj_0000.exr",)"), 37, "");
    expect_bad(dir, "no_file.json", no_file, "missing field \"file\"");
    std::string huge = doc();
    huge.replace(huge.find("1536.0"), 6, "1e999");
    expect_bad(dir, "huge.json", huge, "at line 3: non-finite number");
    std::string nan_angle = doc();
    nan_angle.replace(nan_angle.find("89.45"), 5, "-1e999");
    expect_bad(dir, "nan_angle.json", nan_angle, "at line 9: non-finite number");
    std::string sid_small = doc();
    sid_small.replace(sid_small.find("1536.0"), 6, "999.0");
    expect_bad(dir, "sid_small.json", sid_small, "larger than sad_mm");
    std::string neg_sad = doc();
    neg_sad.replace(neg_sad.find("1000.0"), 6, "-1000.0");
    expect_bad(dir, "neg_sad.json", neg_sad, "positive");
    std::string zero_px = doc();
    zero_px.replace(zero_px.find("[0.8, 0.6]"), 10, "[0.8, 0.0]");
    expect_bad(dir, "zero_px.json", zero_px, "pixel");
    std::string cols0 = doc();
    cols0.replace(cols0.find("512"), 3, "0");
    expect_bad(dir, "cols0.json", cols0, "detector.cols");
    std::string cols_big = doc();
    cols_big.replace(cols_big.find("512"), 3, "20000");
    expect_bad(dir, "cols_big.json", cols_big, "detector.cols");
    std::string cols_frac = doc();
    cols_frac.replace(cols_frac.find("512"), 3, "512.5");
    expect_bad(dir, "cols_frac.json", cols_frac, "integer");
    std::string str_num = doc();
    str_num.replace(str_num.find("1000.0"), 6, "\"1000\"");
    expect_bad(dir, "str_num.json", str_num, "expected a number");
    std::string fmt = doc();
    fmt.replace(fmt.find("lungtrack-geometry"), 18, "rtk-geometry");
    expect_bad(dir, "format.json", fmt, "format");
    std::string ver = doc();
    ver.replace(ver.find("\"version\": 1"), 12, "\"version\": 2");
    expect_bad(dir, "version.json", ver, "version");
    std::string zero = doc();
    zero.replace(zero.find("\"projections\": ["), std::string::npos, "\"projections\": []}");
    expect_bad(dir, "zero.json", zero, "no projections");
    expect_bad(dir, "no_i0.json", doc("", "", "", R"("values": "intensity",)"), "i0");
    expect_bad(dir, "i0_zero.json", doc("", "", "", R"("values": "intensity", "i0": 0,)"), "i0");
    expect_bad(dir, "i0_li.json", doc("", "", "", R"("values": "line_integral", "i0": 100,)"), "i0");
    expect_bad(dir, "values.json", doc("", "", "", R"("values": "counts",)"), "values");
    expect_bad(dir, "idx_neg.json", doc("", "", R"(, "index_in_file": -1)"), "index_in_file");
    expect_bad(dir, "idx_frac.json", doc("", "", R"(, "index_in_file": 1.5)"), "index_in_file");
    expect_bad(dir, "offset.json", doc("", "", R"(, "offset_mm": [1])"), "offset_mm");
    expect_bad(dir, "iso.json", [] {
        std::string s = doc();
        s.replace(s.find("[1.5, -2.0, 3.25]"), 17, "[1.5, -2.0]");
        return s;
    }(), "isocenter_mm");
}
