// RTK geometry XML: RTK's projection matrix (RTK's documentation, computed here by hand for
// simple angles) against our ViewGeometry, a round trip, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "io/rtk_geometry.h"
#include "io/vendor_writers.h"
#include "support/test_support.h"

namespace lt {
namespace {

// A stack of n projections, cols x rows, pixel p mm, centred origin; slice k, pixel (i, j) holds
// 1000k + 10j + i.
void write_stack(const std::string& path, int cols, int rows, int n, double p, glm::dvec2 origin_shift = glm::dvec2(0.0)) {
    GridGeometry gr;
    gr.size = {cols, rows, n};
    gr.spacing_mm = glm::dvec3(p, p, 1.0);
    gr.origin_mm = glm::dvec3(-0.5 * (cols - 1) * p + origin_shift.x, -0.5 * (rows - 1) * p + origin_shift.y, 0.0);
    VolumeF v(gr);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < rows; ++j)
            for (int i = 0; i < cols; ++i) v.at(i, j, k) = float(1000 * k + 10 * j + i);
    write_metaimage(path, v, MetaElementType::Float, false);
}

TEST(RtkGeometry, MatrixOfRtkDocumentationMatchesOurProjection) {
    // Hand values (RTK Geometry.md): theta = 0, no offset: [[-SDD,0,0,0],[0,-SDD,0,0],[0,0,1,-SID]];
    // theta = 90, ProjectionOffsetX = 10: [[-10,0,SDD,10*SID],[0,-SDD,0,0],[1,0,0,-SID]].
    const auto m0 = rtk_projection_matrix(1000, 1536, 0, 0, 0);
    const double e0[12] = {-1536, 0, 0, 0, 0, -1536, 0, 0, 0, 0, 1, -1000};
    const auto m90 = rtk_projection_matrix(1000, 1536, 90, 10, 0);
    const double e90[12] = {-10, 0, 1536, 10000, 0, -1536, 0, 0, 1, 0, 0, -1000};
    for (int k = 0; k < 12; ++k) {
        EXPECT_NEAR(m0[std::size_t(k)], e0[k], 1e-9) << k;
        EXPECT_NEAR(m90[std::size_t(k)], e90[k], 1e-9) << k;
    }
    // Random points and geometries: RTK's pixel (its frame x = our x, y = our z, z = -our y; image
    // row index along RTK's +v) equals ours after the row flip.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    CbctGeometry g;
    g.sad_mm = 1000;
    g.sid_mm = 1536;
    g.detector = {64, 48, 0.8, 1.2};
    for (int t = 0; t < 200; ++t) {
        const double angle = 400.0 * U(rng), ox = 30 * U(rng), oy = 30 * U(rng);
        const glm::dvec3 p{100 * U(rng), 100 * U(rng), 50 * U(rng)};  // braces: drawn in order on every compiler
        const ViewGeometry v = ViewGeometry::make(g, angle, glm::dvec2(ox, -oy));
        glm::dvec2 cr;
        ASSERT_TRUE(v.project(p, cr));
        const auto m = rtk_projection_matrix(g.sad_mm, g.sid_mm, angle, ox, oy);
        const double x = p.x, y = p.z, z = -p.y;
        const double hu = m[0] * x + m[1] * y + m[2] * z + m[3], hv = m[4] * x + m[5] * y + m[6] * z + m[7],
                     hw = m[8] * x + m[9] * y + m[10] * z + m[11];
        const double i = (hu / hw + 0.5 * (g.detector.cols - 1) * 0.8) / 0.8;
        const double j = (hv / hw + 0.5 * (g.detector.rows - 1) * 1.2) / 1.2;
        EXPECT_NEAR(cr.x, i, 1e-7);
        EXPECT_NEAR(cr.y, g.detector.rows - 1 - j, 1e-7);
    }
}

TEST(RtkGeometry, HandWrittenFileAndRoundTrip) {
    const std::string d = test::scratch_dir("rtk_geometry");
    write_stack(d + "/projections.mha", 5, 4, 2, 0.5);
    test::save_text(d + "/geometry.xml",
                    "<?xml version=\"1.0\"?>\n<!DOCTYPE RTKGEOMETRY>\n<RTKThreeDCircularGeometry version=\"3\">\n"
                    "  <SourceToIsocenterDistance>1000</SourceToIsocenterDistance>\n"
                    "  <SourceToDetectorDistance>1536</SourceToDetectorDistance>\n"
                    "  <Projection>\n    <GantryAngle>0</GantryAngle>\n    <Matrix>\n"
                    "      -1536 0 0 0\n      0 -1536 0 0\n      0 0 1 -1000\n    </Matrix>\n  </Projection>\n"
                    "  <Projection>\n    <GantryAngle>90</GantryAngle>\n    <ProjectionOffsetX>10</ProjectionOffsetX>\n"
                    "    <CollimationUInf>20</CollimationUInf>\n    <Matrix>\n"
                    "      -10 0 1536 10000\n      0 -1536 0 0\n      1 0 0 -1000\n    </Matrix>\n  </Projection>\n"
                    "</RTKThreeDCircularGeometry>\n");
    const CbctGeometry g = read_geometry_input(d + "/geometry.xml");
    ASSERT_EQ(g.projections.size(), 2u);
    EXPECT_EQ(g.sad_mm, 1000.0);
    EXPECT_EQ(g.sid_mm, 1536.0);
    EXPECT_EQ(g.detector.cols, 5);
    EXPECT_EQ(g.detector.rows, 4);
    EXPECT_EQ(g.detector.pixel_u_mm, 0.5);
    EXPECT_EQ(g.projections[1].angle_deg, 90.0);
    EXPECT_EQ(g.projections[1].offset_mm, glm::dvec2(10.0, 0.0));
    EXPECT_EQ(g.projections[1].index_in_file, 1);
    const ImageF img = load_projection(g, 1);
    EXPECT_EQ(img.at(2, 0), 1000.0f + 30.0f + 2.0f);  // RTK row 3 is our row 0
    EXPECT_EQ(img.at(2, 3), 1000.0f + 2.0f);

    // Round trip: decreasing, wrapping angles and offsets survive exactly.
    CbctGeometry w = g;
    w.projections[0].angle_deg = 90.0;
    w.projections[0].offset_mm = glm::dvec2(-160.25, 1.5);
    w.projections[1].angle_deg = -270.125;
    w.projections[1].offset_mm = glm::dvec2(0.0, -2.75);
    const std::string rd = test::scratch_dir("rtk_geometry_rt");
    write_stack(rd + "/p.mha", 5, 4, 2, 0.5);
    write_rtk_geometry(rd + "/g.xml", w);
    const CbctGeometry r = read_geometry_input(rd + "/g.xml");
    ASSERT_EQ(r.projections.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(r.projections[i].angle_deg, w.projections[i].angle_deg);
        EXPECT_EQ(r.projections[i].offset_mm, w.projections[i].offset_mm);
    }
    CbctGeometry iso = w;
    iso.isocenter_mm = glm::dvec3(1, 0, 0);
    EXPECT_THROW(write_rtk_geometry(rd + "/iso.xml", iso), std::invalid_argument);
    EXPECT_FALSE(std::filesystem::exists(rd + "/iso.xml"));

    // An image origin off the centre moves the detector centre.
    const std::string od = test::scratch_dir("rtk_geometry_origin");
    write_stack(od + "/p.mha", 5, 4, 2, 0.5, glm::dvec2(3.0, -2.0));
    write_rtk_geometry(od + "/g.xml", w);
    const CbctGeometry o = read_geometry_input(od + "/g.xml");
    EXPECT_EQ(o.projections[0].offset_mm, glm::dvec2(-160.25 + 3.0, 1.5 + 2.0));
}

TEST(RtkGeometry, WithTheVendorFramesRtkReadsDirectly) {
    // rtkelektasynergygeometry's XML next to the .his frames: RTK reads them with its HIS reader.
    const std::string d = test::scratch_dir("rtk_geometry_his");
    for (int f = 0; f < 2; ++f) {
        std::vector<std::uint16_t> px(4 * 2, 0);
        px[1] = std::uint16_t(32768 + f);  // stored row 0, column 1
        test::his_file(4, 2, {px}).save(d + "/frame" + std::to_string(f) + ".his");
    }
    test::save_text(d + "/geometry.xml",
                    "<RTKThreeDCircularGeometry version=\"3\"><SourceToIsocenterDistance>1000</SourceToIsocenterDistance>"
                    "<SourceToDetectorDistance>1536</SourceToDetectorDistance>"
                    "<Projection><GantryAngle>270</GantryAngle><ProjectionOffsetY>-4</ProjectionOffsetY></Projection>"
                    "<Projection><GantryAngle>269</GantryAngle></Projection></RTKThreeDCircularGeometry>");
    const CbctGeometry g = read_geometry_input(d + "/geometry.xml");
    ASSERT_EQ(g.projections.size(), 2u);
    EXPECT_EQ(g.projections[0].format, ProjectionFormat::ElektaHis);
    EXPECT_EQ(g.projections[1].file, "frame1.his");
    EXPECT_DOUBLE_EQ(g.detector.pixel_u_mm, 409.6 / 4);
    EXPECT_EQ(g.projections[0].offset_mm, glm::dvec2(0.0, 4.0));
    const ImageF img = load_projection(g, 0);
    EXPECT_NEAR(img.at(1, 1), std::log(2.0), 1e-6);  // stored row 0 is our row 1
    EXPECT_NEAR(img.at(1, 0), std::log(65536.0 / 65535.0), 1e-6);
}

TEST(RtkGeometry, WhatCannotBeRepresentedIsRefusedByName) {
    const std::string d = test::scratch_dir("rtk_geometry_bad");
    write_stack(d + "/p.mha", 5, 4, 1, 0.5);
    auto check = [&](const std::string& body, const std::string& what, const std::string& head = "version=\"3\"") {
        test::save_text(d + "/g.xml", "<RTKThreeDCircularGeometry " + head +
                                          "><SourceToIsocenterDistance>1000</SourceToIsocenterDistance>"
                                          "<SourceToDetectorDistance>1536</SourceToDetectorDistance>" +
                                          body + "</RTKThreeDCircularGeometry>");
        const std::string msg = test::input_error([&] { read_geometry_input(d + "/g.xml"); });
        EXPECT_NE(msg.find(d + "/g.xml: "), std::string::npos) << msg;
        EXPECT_NE(msg.find(what), std::string::npos) << what << " / " << msg;
    };
    check("<Projection><GantryAngle>1</GantryAngle><OutOfPlaneAngle>2</OutOfPlaneAngle></Projection>", "OutOfPlaneAngle 2");
    check("<Projection><GantryAngle>1</GantryAngle><InPlaneAngle>0.5</InPlaneAngle></Projection>", "InPlaneAngle 0.5");
    check("<SourceOffsetX>3</SourceOffsetX><Projection><GantryAngle>1</GantryAngle></Projection>", "SourceOffsetX 3");
    check("<Projection><GantryAngle>1</GantryAngle><SourceOffsetY>-1</SourceOffsetY></Projection>", "SourceOffsetY -1");
    check("<RadiusCylindricalDetector>500</RadiusCylindricalDetector><Projection><GantryAngle>1</GantryAngle></Projection>",
          "RadiusCylindricalDetector 500");
    check("<Projection><GantryAngle>0</GantryAngle><Matrix>-1536 0 0 0 0 -1536 0 0 0 0 1 -999</Matrix></Projection>",
          "<Matrix> does not match");
    check("<Projection><GantryAngle>0</GantryAngle><Matrix>1 2 3</Matrix></Projection>", "not 12 finite numbers");
    check("<Projection><GantryAngle>1</GantryAngle><Foo>1</Foo></Projection>", "unknown element <Foo>");
    check("<Projection><SourceOffsetX>0</SourceOffsetX></Projection>", "has no <GantryAngle>");
    check("<Projection><GantryAngle>1</GantryAngle></Projection><Projection><GantryAngle>2</GantryAngle></Projection>",
          "has 2 projections, the images hold 1");
    check("<Projection><GantryAngle>1</GantryAngle></Projection>", "version 9", "version=\"9\"");
    write_stack(d + "/p.mha", 5, 4, 2, 0.5);
    check("<Projection><GantryAngle>1</GantryAngle></Projection><Projection><GantryAngle>2</GantryAngle>"
          "<SourceToDetectorDistance>1500</SourceToDetectorDistance></Projection>",
          "one SAD and SID per scan");
    check("", "no <Projection>");
}

}  // namespace
}  // namespace lt
