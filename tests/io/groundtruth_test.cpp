// groundtruth.csv: round trip, column order, malformed rows with their line numbers.
#include "io/groundtruth.h"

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

void expect_bad(const std::string& path, const std::string& text, const std::string& problem) {
    write_file(path, text);
    try {
        read_groundtruth_csv(path);
        ADD_FAILURE() << "expected InputError containing '" << problem << "'";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(path), std::string::npos) << what;
        EXPECT_NE(what.find(problem), std::string::npos) << what;
    }
}

}  // namespace

TEST(GroundTruth, RoundTripIsExact) {
    const std::string dir = test::scratch_dir("gt_rt");
    std::vector<GroundTruthRow> rows;
    for (int i = 0; i < 20; ++i) {
        GroundTruthRow r;
        r.index = i;
        r.angle_deg = -180.0 + 0.545454545 * i;
        r.time_s = i / 5.5;
        r.u_px = 255.5 + 1.0 / 3.0 * i;
        r.v_px = 100.0 - 0.1 * i;
        r.tumor_mm = {1.0 / 7.0, -2.5e-9 * i, 1e5};
        r.displacement_mm = {0.0, -1.25 * i, 3.0 / 11.0};
        rows.push_back(r);
    }
    write_groundtruth_csv(dir + "/gt.csv", rows);
    std::ifstream in(dir + "/gt.csv");
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "index,angle_deg,time_s,u_px,v_px,x_mm,y_mm,z_mm,dx_mm,dy_mm,dz_mm");
    auto back = read_groundtruth_csv(dir + "/gt.csv");
    ASSERT_EQ(back.size(), rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        EXPECT_EQ(back[i].index, rows[i].index);
        EXPECT_EQ(back[i].angle_deg, rows[i].angle_deg);
        EXPECT_EQ(back[i].time_s, rows[i].time_s);
        EXPECT_EQ(back[i].u_px, rows[i].u_px);
        EXPECT_EQ(back[i].v_px, rows[i].v_px);
        EXPECT_EQ(back[i].tumor_mm, rows[i].tumor_mm);
        EXPECT_EQ(back[i].displacement_mm, rows[i].displacement_mm);
    }
}

TEST(GroundTruth, WriterRefusesNonFinite) {
    const std::string dir = test::scratch_dir("gt_nan");
    std::vector<GroundTruthRow> rows(2);
    rows[1].index = 1;
    rows[1].v_px = std::nan("");
    EXPECT_THROW(write_groundtruth_csv(dir + "/gt.csv", rows), std::invalid_argument);
    EXPECT_FALSE(std::filesystem::exists(dir + "/gt.csv"));
}

TEST(GroundTruth, AnyColumnOrderOptionalColumnsExtraColumns) {
    const std::string dir = test::scratch_dir("gt_order");
    write_file(dir + "/a.csv", "v_px, extra ,u_px,index,angle_deg\r\n1.5,zzz,2.5,7,-90\r\n\r\n3,,4,8,-89.5\n\n");
    auto r = read_groundtruth_csv(dir + "/a.csv");
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[0].index, 7);
    EXPECT_EQ(r[0].u_px, 2.5);
    EXPECT_EQ(r[0].v_px, 1.5);
    EXPECT_EQ(r[0].angle_deg, -90.0);
    EXPECT_EQ(r[0].time_s, 0.0);
    EXPECT_EQ(r[1].index, 8);
    EXPECT_EQ(r[1].v_px, 3.0);
}

TEST(GroundTruth, BadFiles) {
    const std::string dir = test::scratch_dir("gt_bad");
    const std::string h = "index,angle_deg,time_s,u_px,v_px\n";
    expect_bad(dir + "/missing.csv", "", "");  // written empty: "empty file"
    expect_bad(dir + "/empty.csv", "", "empty file");
    expect_bad(dir + "/nocol.csv", "index,angle_deg,u_px\n0,0,0\n", "missing required column 'v_px'");
    expect_bad(dir + "/dup.csv", "index,angle_deg,u_px,v_px,u_px\n", "twice");
    expect_bad(dir + "/norows.csv", h, "no data rows");
    expect_bad(dir + "/fields.csv", h + "0,0,0,1,2\n1,0,0,1\n", "line 3: 4 fields");
    expect_bad(dir + "/num.csv", h + "0,0,0,1,2\n1,0,0,1x,2\n", "line 3: bad number '1x' in column u_px");
    expect_bad(dir + "/emptyf.csv", h + "0,0,0,,2\n", "line 2: bad number");
    expect_bad(dir + "/nan.csv", h + "0,0,0,nan,2\n", "line 2: bad number");
    expect_bad(dir + "/inf.csv", h + "0,0,0,1e999,2\n", "line 2: bad number");
    expect_bad(dir + "/idx.csv", h + "0,0,0,1,2\n\n1.5,0,0,1,2\n", "line 4: index");
    expect_bad(dir + "/idxneg.csv", h + "-1,0,0,1,2\n", "line 2: index");
}
