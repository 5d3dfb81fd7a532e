// The RTSTRUCT reader on structure sets built byte by byte (tests/support/dicom_fixture.h), against
// masks computed from the shapes themselves: several contours on a slice, a hole, an empty
// slice between two contoured ones, on HFS and FFS grids; and its refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/vendor_writers.h"  // test::input_error
#include "support/dicom_fixture.h"
#include "io/rtstruct.h"
#include "support/test_support.h"

namespace lt {
namespace {

using test::dcm::Contour;
using test::dcm::Structure;

const std::string kFor = "1.2.826.0.1.3680043.9.7777.2";

Contour polygon(const std::vector<glm::dvec3>& points) {
    Contour c;
    c.points = points;
    return c;
}

Contour rect(double x0, double y0, double x1, double y1, double z) {
    return polygon({{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}});
}

const glm::dvec2 kTri[3] = {{2.3, 2.1}, {15.7, 3.2}, {6.1, 14.9}};

double side(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); }

// The shapes, in patient coordinates: at z = 2 a square ring (a 10 mm square with a 3 mm square
// hole) and a separate 3 x 3 mm island; at z = 6 a triangle; nothing at z = 4 between them.
bool inside(const glm::dvec3& p) {
    auto in_box = [&](double x0, double y0, double x1, double y1) { return p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1; };
    if (std::abs(p.z - 2.0) < 1e-6)
        return (in_box(2.5, 2.5, 12.5, 12.5) && !in_box(5.5, 5.5, 8.5, 8.5)) || in_box(14.5, 3.5, 17.5, 6.5);
    if (std::abs(p.z - 6.0) < 1e-6) {
        const glm::dvec2 q{p.x, p.y};
        const double a = side(kTri[0], kTri[1], q), b = side(kTri[1], kTri[2], q), c = side(kTri[2], kTri[0], q);
        return (a > 0 && b > 0 && c > 0) || (a < 0 && b < 0 && c < 0);
    }
    return false;
}

Structure gtv() {
    Structure s;
    s.number = 3;
    s.name = "GTV";
    s.contours = {rect(2.5, 2.5, 12.5, 12.5, 2.0), rect(5.5, 5.5, 8.5, 8.5, 2.0), rect(14.5, 3.5, 17.5, 6.5, 2.0),
                  polygon({{kTri[0].x, kTri[0].y, 6.0}, {kTri[1].x, kTri[1].y, 6.0}, {kTri[2].x, kTri[2].y, 6.0}})};
    return s;
}

Structure lung() {
    Structure s;
    s.number = 7;
    s.name = "Lung L";
    s.contours = {rect(0.5, 0.5, 18.5, 18.5, 4.0)};
    return s;
}

std::string write_rs(const std::string& name, const std::vector<Structure>& st, const std::string& file_for = kFor) {
    const std::string path = test::scratch_dir("dicom_rs_" + name) + "/RS.dcm";
    test::dcm::write_bytes(path, test::dcm::part10(test::dcm::rtstruct_dataset(st, file_for)));
    return path;
}

GridGeometry hfs_grid() {
    GridGeometry g;
    g.size = {20, 20, 6};
    g.spacing_mm = {1.0, 1.0, 2.0};
    return g;
}

// Feet first: i toward the patient's right, k toward the feet.
GridGeometry ffs_grid() {
    GridGeometry g = hfs_grid();
    g.origin_mm = {19.0, 0.0, 10.0};
    g.direction = glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, -1));
    return g;
}

TEST(DicomRtstruct, ContoursHolesAndEmptySlicesMatchTheShapes) {
    const std::string rs = write_rs("shapes", {lung(), gtv()});
    for (const GridGeometry& g : {hfs_grid(), ffs_grid()}) {
        const VolumeU8 m = read_rtstruct_mask(rs, "gtv", g, kFor);  // names match case-insensitively
        int wrong = 0, in = 0;
        for (int k = 0; k < 6; ++k)
            for (int j = 0; j < 20; ++j)
                for (int i = 0; i < 20; ++i) {
                    const bool expect = inside(g.index_to_world(glm::dvec3(i, j, k)));
                    in += expect;
                    if ((m.at(i, j, k) != 0) != expect) ++wrong;
                }
        EXPECT_EQ(wrong, 0);
        EXPECT_GT(in, 100 - 9 + 9 + 50);  // the ring, the island and the triangle are all there
        // The slice between the two contoured ones stays empty (no interpolation).
        const int k_mid = int(std::lround(g.world_to_index({0, 0, 4.0}).z));
        for (int j = 0; j < 20; ++j)
            for (int i = 0; i < 20; ++i) ASSERT_EQ(m.at(i, j, k_mid), 0);
    }
    const auto names = rtstruct_structure_names(rs);
    EXPECT_EQ(names, (std::vector<std::string>{"Lung L", "GTV"}));
}

TEST(DicomRtstruct, RefusalsNameTheProblem) {
    const GridGeometry g = hfs_grid();
    {
        const std::string rs = write_rs("missing", {lung(), gtv()});
        const std::string msg = test::input_error([&] { read_rtstruct_mask(rs, "PTV", g, kFor); });
        EXPECT_NE(msg.find("no structure 'PTV' (structures: 'Lung L', 'GTV')"), std::string::npos) << msg;
    }
    {
        Structure s = gtv();
        s.frame_of_reference_uid = "1.2.3.4.5";
        const std::string rs = write_rs("for", {s});
        const std::string msg = test::input_error([&] { read_rtstruct_mask(rs, "GTV", g, kFor); });
        EXPECT_NE(msg.find("1.2.3.4.5"), std::string::npos) << msg;
        EXPECT_NE(msg.find(kFor), std::string::npos) << msg;
    }
    {
        Structure s = gtv();
        s.contours[2].points[1].z = 2.3;
        const std::string rs = write_rs("off_plane", {s});
        const std::string msg = test::input_error([&] { read_rtstruct_mask(rs, "GTV", g, kFor); });
        EXPECT_NE(msg.find("contour 3 of 'GTV' is off the CT's slice planes: a point lies 0.300 mm"), std::string::npos)
            << msg;
    }
    {
        Structure s = gtv();
        s.contours.push_back(rect(1, 1, 3, 3, 40.0));
        const std::string rs = write_rs("outside", {s});
        const std::string msg = test::input_error([&] { read_rtstruct_mask(rs, "GTV", g, kFor); });
        EXPECT_NE(msg.find("contour 5 of 'GTV' lies outside the CT's slices"), std::string::npos) << msg;
    }
    {  // a contour reaching far beyond the grid is clipped to it, not overflowed
        Structure s = gtv();
        s.contours.push_back(rect(-1e12, 15.5, 1e12, 17.5, 2.0));
        const std::string rs = write_rs("far", {s});
        const VolumeU8 m = read_rtstruct_mask(rs, "GTV", g, kFor);
        EXPECT_EQ(m.at(0, 16, 1), 1);
        EXPECT_EQ(m.at(19, 17, 1), 1);
        EXPECT_EQ(m.at(0, 18, 1), 0);
    }
    {
        Structure s = gtv();
        s.contours[0].declared_points = 5;
        const std::string rs = write_rs("count", {s});
        const std::string msg = test::input_error([&] { read_rtstruct_mask(rs, "GTV", g, kFor); });
        EXPECT_NE(msg.find("NumberOfContourPoints (3006,0046) is 5 but ContourData (3006,0050) holds 4 points"),
                  std::string::npos)
            << msg;
    }
    {
        Structure s = gtv();
        for (Contour& c : s.contours) c.type = "POINT";
        const std::string rs = write_rs("points", {s});
        const std::string msg = test::input_error([&] { read_rtstruct_mask(rs, "GTV", g, kFor); });
        EXPECT_NE(msg.find("has no CLOSED_PLANAR contour"), std::string::npos) << msg;
    }
    {  // truncated
        const std::string rs = write_rs("truncated", {gtv()});
        std::ifstream f(rs, std::ios::binary);
        const std::string b(std::istreambuf_iterator<char>(f), {});
        test::dcm::write_bytes(rs, b.substr(0, b.size() - 40));
        const std::string msg = test::input_error([&] { read_rtstruct_mask(rs, "GTV", g, kFor); });
        EXPECT_EQ(msg.rfind(rs + ": ", 0), 0u) << msg;
    }
}

// Through case_inputs, as every command reads it: the CT must be the DICOM series.
TEST(DicomRtstruct, TumorInputNeedsTheStructureNameAndTheDicomCt) {
    const std::string ct_dir = test::scratch_dir("dicom_rs_ct");
    for (int k = 0; k < 6; ++k) {
        test::dcm::CtSlice s;
        s.rows = s.cols = 20;
        s.position = {0.0, 0.0, 2.0 * k};
        s.pixels.assign(400, std::int16_t(-700 + k));
        s.sop_instance_uid += "." + std::to_string(k);
        test::dcm::write_bytes(ct_dir + "/CT" + std::to_string(k), test::dcm::part10(test::dcm::ct_slice_dataset(s)));
    }
    const std::string rs = write_rs("case_inputs", {lung(), gtv()});
    CaseInfo info;
    const VolumeF ct = read_ct_input(ct_dir, "", &info);
    const VolumeU8 m = read_tumor_input(rs, "GTV", ct, info);
    EXPECT_TRUE(m.grid.same_grid(ct.grid));
    EXPECT_EQ(m.at(3, 3, 1), 1);
    EXPECT_EQ(m.at(7, 7, 1), 0);  // the hole

    const std::string no_name = test::input_error([&] { read_tumor_input(rs, "", ct, info); });
    EXPECT_NE(no_name.find("--structure NAME (structures: 'Lung L', 'GTV')"), std::string::npos) << no_name;
    const std::string no_for = test::input_error([&] { read_tumor_input(rs, "GTV", ct, CaseInfo{}); });
    EXPECT_NE(no_for.find("needs the DICOM CT series"), std::string::npos) << no_for;
    const std::string not_rs = test::input_error([&] { read_tumor_input(ct_dir + "/CT0", "GTV", ct, info); });
    EXPECT_NE(not_rs.find("CT0: not an RTSTRUCT"), std::string::npos) << not_rs;
}

}  // namespace
}  // namespace lt
