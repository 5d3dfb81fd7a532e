// Vendor scan folders through read_geometry_input and load_projection: Elekta XVI
// (_Frames.xml + .his) and Varian (Scan.xml + .xim/.hnd + air frames), with their refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/elekta_xvi.h"
#include "io/projection_io.h"
#include "io/varian_scan.h"
#include "io/vendor_frames.h"
#include "io/vendor_writers.h"
#include "support/test_support.h"

namespace lt {
namespace {

namespace fs = std::filesystem;
using test::Bytes;

std::string frame_xml(double angle, double uc, double vc, bool exposed = true, bool inactive = false) {
    return "<Frame><Seq>1</Seq><DeltaMS>250</DeltaMS><HasPixelFactor>false</HasPixelFactor><PixelFactor>1</PixelFactor>"
           "<GantryAngle>" + std::to_string(angle) + "</GantryAngle><Exposed>" + (exposed ? "true" : "false") +
           "</Exposed><MVOn>false</MVOn><UCentre>" + std::to_string(uc) + "</UCentre><VCentre>" + std::to_string(vc) +
           "</VCentre><Inactive>" + (inactive ? "true" : "false") + "</Inactive></Frame>";
}

// 4 columns x 3 rows; frame f's pixel (c, r) as stored holds 1000·f + 10·r + c.
std::vector<std::uint16_t> his_pixels(int f) {
    std::vector<std::uint16_t> px;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) px.push_back(std::uint16_t(1000 * f + 10 * r + c));
    return px;
}

TEST(XviScan, FramesAnglesOffsetsSkipsAndFlip) {
    const std::string d = test::scratch_dir("xvi_scan");
    for (int f = 0; f < 4; ++f) test::his_file(4, 3, {his_pixels(f + 1)}).save(d + "/0000" + std::to_string(f) + ".his");
    test::save_text(d + "/_Frames.xml", "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<ProjectionImages><Frames>" +
                                            frame_xml(10.5, 1.5, -2.0) + frame_xml(5.0, 1.5, -2.0, false) +
                                            frame_xml(0.5, 1.5, -2.0, true, true) + frame_xml(-4.5, 2.5, 3.0) +
                                            "</Frames></ProjectionImages>");
    const CbctGeometry g = read_geometry_input(d);
    ASSERT_EQ(g.projections.size(), 2u);  // unexposed and inactive frames skipped
    EXPECT_EQ(g.projections[0].angle_deg, 10.5);
    EXPECT_EQ(g.projections[1].angle_deg, -4.5);  // as written, not wrapped to 355.5
    EXPECT_EQ(g.projections[1].file, "00003.his");
    EXPECT_EQ(g.projections[0].offset_mm, glm::dvec2(-1.5, -2.0));
    EXPECT_EQ(g.projections[1].offset_mm, glm::dvec2(-2.5, 3.0));
    EXPECT_EQ(g.sad_mm, 1000.0);
    EXPECT_EQ(g.sid_mm, 1536.0);
    EXPECT_EQ(g.detector.cols, 4);
    EXPECT_EQ(g.detector.rows, 3);
    EXPECT_DOUBLE_EQ(g.detector.pixel_u_mm, 409.6 / 4);
    EXPECT_DOUBLE_EQ(g.projections[0].time_s, 0.25);
    // Pixels: the stored first row is our last row; values ln(65536 / (65536 - s)).
    const ImageF img = load_projection(g, 1);
    EXPECT_NEAR(img.at(2, 2), std::log(65536.0 / (65536.0 - 4002.0)), 1e-6);
    EXPECT_NEAR(img.at(3, 0), std::log(65536.0 / (65536.0 - 4023.0)), 1e-6);
    // Also through the file name of _Frames.xml.
    EXPECT_EQ(read_geometry_input(d + "/_Frames.xml").projections.size(), 2u);
}

TEST(XviScan, MissingTagsAndCountMismatchAreRefused) {
    const std::string d = test::scratch_dir("xvi_scan_bad");
    test::his_file(4, 3, {his_pixels(1)}).save(d + "/a.his");
    test::save_text(d + "/_Frames.xml", "<ProjectionImages><Frames><Frame><GantryAngle>1</GantryAngle><UCentre>0</UCentre>"
                                        "</Frame></Frames></ProjectionImages>");
    EXPECT_NE(test::input_error([&] { read_geometry_input(d); }).find("has no <VCentre>"), std::string::npos);
    test::save_text(d + "/_Frames.xml", "<ProjectionImages><Frames>" + frame_xml(1, 0, 0) + frame_xml(2, 0, 0) +
                                            "</Frames></ProjectionImages>");
    EXPECT_NE(test::input_error([&] { read_geometry_input(d); }).find("lists 2 frames, the folder holds 1"), std::string::npos);
    test::save_text(d + "/_Frames.xml", "<ProjectionImages><Frames>" + frame_xml(1, 0, 0) + "</Frame></ProjectionImages>");
    EXPECT_NE(test::input_error([&] { read_geometry_input(d); }).find("malformed XML"), std::string::npos);
    test::save_text(d + "/_Frames.xml", "<Other/>");
    EXPECT_NE(test::input_error([&] { read_geometry_input(d); }).find("expected <ProjectionImages>"), std::string::npos);
    // Through the command line: one line naming the file, exit status 2.
    test::save_text(d + "/_Frames.xml", "<ProjectionImages><Frames>" + frame_xml(1, 0, 0) + "</Frames></ProjectionImages>");
    Bytes cut = test::his_file(4, 3, {his_pixels(1)});
    cut.b.resize(cut.b.size() - 2);
    cut.save(d + "/a.his");
    const test::RunResult r = test::run_lungtrack("drr --ct none.mha --geometry " + d + " --out " + d + "/drr");
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_NE(r.output.find(d + "/a.his: file of " + std::to_string(cut.b.size()) + " bytes does not match its header"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(d + "/drr"));
    const std::string empty = test::scratch_dir("xvi_scan_none");
    EXPECT_NE(test::input_error([&] { read_geometry_input(empty); }).find("neither an Elekta XVI scan"), std::string::npos);
}

// A TrueBeam folder: frames under Acquisitions/, the air frame in Calibrations/Air-*/.
TEST(VarianScan, TrueBeamAirAndNormChamberAndPanelOffsets) {
    const std::string d = test::scratch_dir("truebeam_scan");
    fs::create_directories(d + "/Acquisitions/7");
    fs::create_directories(d + "/Calibrations/Air-1/Factory");
    test::save_text(d + "/Scan.xml",
                    "<?xml version=\"1.0\"?><Scan xmlns=\"http://baden.varian.com/cr.xsd\" Version=\"2.0\"><Acquisitions>"
                    "<SID>1500</SID><SAD>1000</SAD><ImagerSizeX>3</ImagerSizeX><ImagerSizeY>2</ImagerSizeY>"
                    "<ImagerResX>0.5</ImagerResX><ImagerResY>0.25</ImagerResY><ImagerLat>-160</ImagerLat>"
                    "<FrameRate>10</FrameRate><Bowtie>None</Bowtie></Acquisitions></Scan>");
    // Air 4000 counts at norm chamber 100; frames at chamber 50: I0 = 2000.
    test::xim_file(3, 2, std::vector<std::uint32_t>(6, 4000), false,
                   {{"KVNormChamber", test::xim_double(100.0)}, {"GantryRtn", test::xim_double(0.0)}})
        .save(d + "/Calibrations/Air-1/Factory/Filter.xim");
    const std::vector<std::uint32_t> px = {2000, 1000, 500, 250, 2000, 20};
    test::xim_file(3, 2, px, true,
                   {{"KVNormChamber", test::xim_double(50.0)}, {"KVSourceRtn", test::xim_double(-30.0)},
                    {"KVDetectorLat", test::xim_double(-15.0)}, {"KVDetectorLng", test::xim_double(0.5)}})
        .save(d + "/Acquisitions/7/Proj_00000.xim");
    test::xim_file(3, 2, px, false, {{"KVNormChamber", test::xim_double(50.0)}, {"GantryRtn", test::xim_double(100.0)}})
        .save(d + "/Acquisitions/7/Proj_00001.xim");
    test::xim_file(0, 0, {}, false, {{"GantryRtn", test::xim_double(101.0)}}).save(d + "/Acquisitions/7/Proj_00002.xim");
    const CbctGeometry g = read_geometry_input(d);
    ASSERT_EQ(g.projections.size(), 2u);  // the 0x0 frame is skipped
    EXPECT_EQ(g.sad_mm, 1000.0);
    EXPECT_EQ(g.sid_mm, 1500.0);
    EXPECT_EQ(g.detector.pixel_u_mm, 0.5);
    EXPECT_EQ(g.detector.pixel_v_mm, 0.25);
    EXPECT_EQ(g.projections[0].angle_deg, -30.0);   // KVSourceRtn as written
    EXPECT_EQ(g.projections[1].angle_deg, 190.0);   // GantryRtn + 90
    EXPECT_EQ(g.projections[0].offset_mm, glm::dvec2(-150.0, -5.0));  // KVDetectorLat/Lng in cm
    EXPECT_EQ(g.projections[1].offset_mm, glm::dvec2(-160.0, 0.0));   // ImagerLat (mm)
    EXPECT_DOUBLE_EQ(g.projections[1].time_s, 0.1);
    for (std::size_t i = 0; i < 2; ++i) {
        const ImageF img = load_projection(g, i);
        // Row flip: stored row 0 is our row 1.
        EXPECT_NEAR(img.at(0, 1), 0.0, 1e-6);
        EXPECT_NEAR(img.at(1, 1), std::log(2.0), 1e-6);
        EXPECT_NEAR(img.at(2, 1), std::log(4.0), 1e-6);
        EXPECT_NEAR(img.at(0, 0), std::log(8.0), 1e-6);
        EXPECT_NEAR(img.at(2, 0), std::log(100.0), 1e-6);
    }
    // Refusals: no air frame; the couch moving; mixed kinds; missing Scan.xml tags.
    fs::rename(d + "/Calibrations", d + "/Calib_moved");
    EXPECT_NE(test::input_error([&] { read_geometry_input(d); }).find("no air frame"), std::string::npos);
    fs::rename(d + "/Calib_moved", d + "/Calibrations");
    test::xim_file(3, 2, px, false, {{"KVSourceRtn", test::xim_double(5.0)}, {"CouchVrt", test::xim_double(0.5)}})
        .save(d + "/Acquisitions/7/Proj_00003.xim");
    EXPECT_NE(test::input_error([&] { read_geometry_input(d); }).find("the couch moves during the scan (CouchVrt"),
              std::string::npos);
    fs::remove(d + "/Acquisitions/7/Proj_00003.xim");
    test::hnd_file(4, 3, std::vector<std::uint32_t>(12, 5), {}).save(d + "/Acquisitions/7/Proj_00004.hnd");
    EXPECT_NE(test::input_error([&] { read_geometry_input(d); }).find("both .xim and .hnd"), std::string::npos);
    fs::remove(d + "/Acquisitions/7/Proj_00004.hnd");
    test::save_text(d + "/Scan.xml", "<Scan><Acquisitions><SID>1500</SID></Acquisitions></Scan>");
    EXPECT_NE(test::input_error([&] { read_geometry_input(d); }).find("<Acquisitions> has no <SAD>"), std::string::npos);
}

TEST(VarianScan, ObiHalfFanHndWithoutAirUsesRtkI0) {
    const std::string d = test::scratch_dir("obi_scan");
    test::save_text(d + "/Scan.xml",
                    "<Scan><Acquisitions><CalibratedSAD>1000.5</CalibratedSAD><CalibratedSID>1499</CalibratedSID>"
                    "<CalibratedDetectorOffsetX>1.25</CalibratedDetectorOffsetX>"
                    "<CalibratedDetectorOffsetY>-0.75</CalibratedDetectorOffsetY><FanType>HalfFan</FanType>"
                    "<DetectorPosLat>148</DetectorPosLat></Acquisitions></Scan>");
    std::vector<std::uint32_t> px(16 * 5, 139000);
    px[3] = 13900;
    test::HndHeader h;
    h.kv_angle_deg = 270.0;
    h.pixel_mm = 0.784;
    test::hnd_file(16, 5, px, h).save(d + "/Proj_0.hnd");
    h.kv_angle_deg = 269.5;
    test::hnd_file(16, 5, px, h).save(d + "/Proj_1.hnd");
    const CbctGeometry g = read_geometry_input(d + "/Scan.xml");
    ASSERT_EQ(g.projections.size(), 2u);
    EXPECT_EQ(g.sad_mm, 1000.5);
    EXPECT_EQ(g.sid_mm, 1499.0);
    EXPECT_EQ(g.projections[1].angle_deg, 269.5);
    EXPECT_EQ(g.projections[0].offset_mm, glm::dvec2(149.25, 0.75));  // offsetX + DetectorPosLat, -offsetY
    EXPECT_EQ(g.detector.pixel_u_mm, 0.784);
    const ImageF img = load_projection(g, 0);
    EXPECT_NEAR(img.at(3, 4), std::log(10.0), 1e-6);  // stored row 0 -> our row 4
    EXPECT_NEAR(img.at(3, 0), 0.0, 1e-6);
    test::save_text(d + "/Scan.xml",
                    "<Scan><Acquisitions><CalibratedSAD>1000</CalibratedSAD><CalibratedSID>1500</CalibratedSID>"
                    "<CalibratedDetectorOffsetX>0</CalibratedDetectorOffsetX><CalibratedDetectorOffsetY>0"
                    "</CalibratedDetectorOffsetY><FanType>HalfFan</FanType></Acquisitions></Scan>");
    EXPECT_NE(test::input_error([&] { read_geometry_input(d); }).find("no <DetectorPosLat>"), std::string::npos);
}

}  // namespace
}  // namespace lt
