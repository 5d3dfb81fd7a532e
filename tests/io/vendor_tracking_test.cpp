// Issue #11's done-means for projections: a synthetic scan (lungtrack synth --preset small)
// rewritten as an Elekta XVI scan (.his + _Frames.xml, angles that decrease and wrap past 0°),
// a TrueBeam scan (.xim + Scan.xml + air frame, half-fan) and an OBI scan (.hnd, half-fan), by the
// test-side writers of tests/io/vendor_writers.h, tracks the same as the native series: every
// projection within 0.25 px, same statuses. Also `convert` of a vendor scan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <unistd.h>

#include "app/convert.h"
#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/geometry_json.h"
#include "io/projection_io.h"
#include "io/vendor_writers.h"
#include "renderer/scene.h"
#include "support/test_support.h"
#include "tracking/cpu_backend.h"
#include "tracking/tracker.h"

namespace lt {
namespace {

namespace fs = std::filesystem;

constexpr int kProjections = 36;  // every 10°: half the small preset's, to keep the test short

struct Phantom {
    std::string dir;
    CbctGeometry g;
    VolumeF ct;
    VolumeU8 label;
    Scene scene;
};

Phantom make_phantom(const std::string& name, const std::string& extra) {
    Phantom p;
    // One folder per process: ctest runs these tests as parallel processes (see track_cli_test.cpp).
    p.dir = test::scratch_dir(name + "_" + std::to_string(getpid()));
    const test::RunResult r = test::run_lungtrack("synth --preset small --projections " + std::to_string(kProjections) +
                                                  " " + extra + " --out " + p.dir);
    if (r.exit_status != 0) ADD_FAILURE() << "synth failed: " << r.output;
    p.g = read_geometry_input(p.dir + "/geometry.json");
    p.ct = read_ct_input(p.dir + "/ct.mha");
    p.label = read_tumor_input(p.dir + "/tumor.mha", "", p.ct);
    p.scene = make_scene(p.ct, p.label);
    return p;
}
const Phantom& centred() {
    static const Phantom p = make_phantom("vendor_track_centred", "");
    return p;
}
const Phantom& half_fan() {
    static const Phantom p = make_phantom("vendor_track_halffan", "--detector-offset-mm 40,0");
    return p;
}

std::vector<TrackResult> track_all(const Phantom& p, const CbctGeometry& g) {
    CpuBackendOptions bopt;
    bopt.drr.method = default_tracking_drr_method(p.ct.grid);
    CpuBackend backend(p.scene, bopt);
    Tracker tracker(backend, p.scene, g);
    std::vector<TrackResult> out;
    for (std::size_t i = 0; i < g.projections.size(); ++i) out.push_back(tracker.track(i, load_projection(g, i)));
    return out;
}

// The native geometry on the vendor scan's clock: the tracker's status checks use the time
// between frames, and the vendor writers here stamp their own frame times (what these tests
// compare is pixels, angles and offsets, not clocks).
CbctGeometry on_clock_of(CbctGeometry native, const CbctGeometry& vendor) {
    for (std::size_t i = 0; i < native.projections.size() && i < vendor.projections.size(); ++i)
        native.projections[i].time_s = vendor.projections[i].time_s;
    return native;
}

// Same tracking: every projection within 0.25 px (after `shift`), same status.
void expect_same_tracking(const std::vector<TrackResult>& native, const std::vector<TrackResult>& vendor,
                          glm::dvec2 shift = glm::dvec2(0.0)) {
    ASSERT_EQ(native.size(), vendor.size());
    int ok = 0, within = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < native.size(); ++i) {
        ok += native[i].status == TrackStatus::Ok || native[i].status == TrackStatus::Recovered;
        const double d = std::hypot(vendor[i].u_px - shift.x - native[i].u_px, vendor[i].v_px - shift.y - native[i].v_px);
        within += d <= 0.25;
        worst = std::max(worst, std::isnan(d) ? 1e9 : d);
        EXPECT_TRUE(d <= 0.25) << "projection " << i << ": " << d << " px apart";
        EXPECT_EQ(native[i].status, vendor[i].status) << "projection " << i;
    }
    std::printf("vendor vs native: %d of %zu within 0.25 px, largest difference %.4f px, native ok/recovered %d\n", within,
                native.size(), worst, ok);
    // The native tracking itself must be good, or agreeing with it would prove little.
    EXPECT_GE(ok, int(native.size()) - 1);
    EXPECT_GE(within, int(std::ceil(0.99 * double(native.size()))));
}

std::vector<ImageF> native_frames(const CbctGeometry& g) {
    std::vector<ImageF> f;
    for (std::size_t i = 0; i < g.projections.size(); ++i) f.push_back(load_projection(g, i));
    return f;
}

// Our image (row 0 superior) as a vendor frame stores it: first stored row inferior.
template <class T, class F>
std::vector<T> stored(const ImageF& img, F&& value) {
    std::vector<T> px;
    px.reserve(img.px.size());
    for (int r = img.height - 1; r >= 0; --r)
        for (int c = 0; c < img.width; ++c) px.push_back(T(value(double(img.at(c, r)))));
    return px;
}

TEST(VendorTracking, ElektaXviDecreasingWrappingAnglesTracksLikeNative) {
    const Phantom& p = centred();
    ASSERT_EQ(p.g.projections.size(), std::size_t(kProjections));
    const std::vector<ImageF> frames = native_frames(p.g);
    // XVI's 409.6 mm panel at the small preset's 1.6 mm pixel: 256 columns; the simulated 128
    // sit in its centre, air (stored 0) around them.
    const int n = p.g.detector.cols, big = 256, pad = (big - n) / 2;
    ASSERT_DOUBLE_EQ(409.6 / big, p.g.detector.pixel_u_mm);
    // A gantry turning from 90° down to -260°: native indices 9, 8, ..., 0, 35, ..., 10, each
    // frame stamped with its native time (the breathing is the native scan's, so is the clock).
    std::vector<std::size_t> order;
    for (int k = 9; k >= 0; --k) order.push_back(std::size_t(k));
    for (int k = kProjections - 1; k >= 10; --k) order.push_back(std::size_t(k));
    const std::string d = test::scratch_dir("vendor_track_xvi");
    std::string xml = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\r\n<ProjectionImages>\r\n  <Frames>\r\n";
    CbctGeometry ref = p.g;
    ref.projections.clear();
    for (std::size_t i = 0; i < order.size(); ++i) {
        const std::size_t k = order[i];
        ref.projections.push_back(p.g.projections[k]);
        ImageF padded(big, big, 0.0f);
        for (int r = 0; r < n; ++r)
            for (int c = 0; c < n; ++c) padded.at(c + pad, r + pad) = frames[k].at(c, r);
        const auto px = stored<std::uint16_t>(padded, [](double li) {
            return std::clamp(std::lround(65536.0 * (1.0 - std::exp(-li))), 0L, 65534L);
        });
        char name[32];
        std::snprintf(name, sizeof name, "/%05zu.his", i);
        test::his_file(big, big, {px}).save(d + name);
        double angle = p.g.projections[k].angle_deg;
        if (angle > 90.0) angle -= 360.0;
        xml += "    <Frame><Seq>" + std::to_string(i + 1) + "</Seq><DeltaMS>" + std::to_string(std::lround(1000.0 * p.g.projections[k].time_s)) +
               "</DeltaMS><GantryAngle>" + std::to_string(angle) + "</GantryAngle><Exposed>True</Exposed>"
               "<UCentre>0</UCentre><VCentre>0</VCentre><Inactive>False</Inactive></Frame>\r\n";
    }
    test::save_text(d + "/_Frames.xml", xml + "  </Frames>\r\n</ProjectionImages>\r\n");

    CbctGeometry xvi = read_geometry_input(d);
    ASSERT_EQ(xvi.projections.size(), order.size());
    EXPECT_EQ(xvi.projections[10].angle_deg, -10.0);  // kept as written
    EXPECT_EQ(xvi.projections.back().angle_deg, -260.0);
    xvi.isocenter_mm = p.g.isocenter_mm;  // the isocentre comes from the plan, not the scan folder
    expect_same_tracking(track_all(p, on_clock_of(ref, xvi)), track_all(p, xvi), glm::dvec2(pad, pad));

    // `convert` writes the same line integrals as EXR with a geometry.json.
    const std::string out = test::scratch_dir("vendor_track_xvi_converted");
    const glm::dvec3 iso = p.g.isocenter_mm;
    char iso_arg[128];
    std::snprintf(iso_arg, sizeof iso_arg, "%.17g,%.17g,%.17g", iso.x, iso.y, iso.z);
    ASSERT_EQ(convert_projections(CommandArgs{"--projections", d, "--out", out, "--isocenter-mm", iso_arg, "--quiet"}), 0);
    EXPECT_THROW(convert_projections(CommandArgs{"--projections", d, "--out", out, "--bogus", "1"}), UsageError);
    const CbctGeometry conv = read_geometry_input(out);  // the folder of the converted set
    EXPECT_EQ(conv.isocenter_mm, iso);
    EXPECT_EQ(conv.detector.cols, big);
    ASSERT_EQ(conv.projections.size(), xvi.projections.size());
    EXPECT_EQ(conv.projections[10].angle_deg, -10.0);
    const ImageF a = load_projection(xvi, 3), b = load_projection(conv, 3);
    EXPECT_EQ(a.px, b.px);
}

TEST(VendorTracking, TrueBeamXimHalfFanWithAirFrameTracksLikeNative) {
    const Phantom& p = half_fan();
    ASSERT_EQ(p.g.projections[0].offset_mm, glm::dvec2(40.0, 0.0));
    const std::vector<ImageF> frames = native_frames(p.g);
    const int n = p.g.detector.cols;
    const std::string d = test::scratch_dir("vendor_track_xim");
    fs::create_directories(d + "/Acquisitions/1");
    fs::create_directories(d + "/Calibrations/Air-0");
    test::save_text(d + "/Scan.xml",
                    "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<Scan xmlns=\"http://baden.varian.com/cr.xsd\" "
                    "Version=\"2.0\"><Acquisitions><SID>1536</SID><SAD>1000</SAD><ImagerSizeX>128</ImagerSizeX>"
                    "<ImagerSizeY>128</ImagerSizeY><ImagerResX>1.6</ImagerResX><ImagerResY>1.6</ImagerResY>"
                    "<ImagerLat>40</ImagerLat><Fan>Half</Fan><Bowtie>None</Bowtie></Acquisitions></Scan>");
    const double air = 60000.0, air_chamber = 100.0;
    test::xim_file(n, n, std::vector<std::uint32_t>(std::size_t(n) * n, std::uint32_t(air)), true,
                   {{"KVNormChamber", test::xim_double(air_chamber)}, {"GantryRtn", test::xim_double(0.0)}})
        .save(d + "/Calibrations/Air-0/Filter.xim");
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const double chamber = 50.0 + double(i), i0 = air * chamber / air_chamber;
        const auto px = stored<std::uint32_t>(frames[i], [&](double li) { return std::lround(i0 * std::exp(-li)); });
        const double angle = p.g.projections[i].angle_deg;
        char name[48];
        std::snprintf(name, sizeof name, "/Acquisitions/1/Proj_%05zu.xim", i);
        test::xim_file(n, n, px, i % 2 == 0,
                       {{"KVSourceRtn", test::xim_double(angle)}, {"GantryRtn", test::xim_double(angle - 90.0)},
                        {"KVNormChamber", test::xim_double(chamber)}, {"KVDetectorLat", test::xim_double(4.0)},
                        {"KVDetectorLng", test::xim_double(0.0)}, {"PixelWidth", test::xim_double(0.16)},
                        {"PixelHeight", test::xim_double(0.16)}})
            .save(d + name);
    }
    CbctGeometry xim = read_geometry_input(d);
    ASSERT_EQ(xim.projections.size(), frames.size());
    EXPECT_NEAR(xim.projections[5].offset_mm.x, 40.0, 1e-9);
    xim.isocenter_mm = p.g.isocenter_mm;
    expect_same_tracking(track_all(p, on_clock_of(p.g, xim)), track_all(p, xim));
}

TEST(VendorTracking, ObiHndHalfFanTracksLikeNative) {
    const Phantom& p = half_fan();
    const std::vector<ImageF> frames = native_frames(p.g);
    const int n = p.g.detector.cols;
    const std::string d = test::scratch_dir("vendor_track_hnd");
    test::save_text(d + "/Scan.xml",
                    "<Scan><Acquisitions><CalibratedSAD>1000</CalibratedSAD><CalibratedSID>1536</CalibratedSID>"
                    "<CalibratedDetectorOffsetX>-108</CalibratedDetectorOffsetX><CalibratedDetectorOffsetY>0"
                    "</CalibratedDetectorOffsetY><FanType>HalfFan</FanType><DetectorPosLat>148</DetectorPosLat>"
                    "</Acquisitions></Scan>");
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const auto px = stored<std::uint32_t>(frames[i], [](double li) { return std::lround(139000.0 * std::exp(-li)); });
        test::HndHeader h;
        h.kv_angle_deg = p.g.projections[i].angle_deg;
        h.gantry_deg = h.kv_angle_deg - 90.0;
        h.pixel_mm = 1.6;
        h.idu_lat_cm = 14.8;
        char name[32];
        std::snprintf(name, sizeof name, "/Proj_%05zu.hnd", i);
        test::hnd_file(n, n, px, h).save(d + name);
    }
    CbctGeometry hnd = read_geometry_input(d);
    ASSERT_EQ(hnd.projections.size(), frames.size());
    EXPECT_NEAR(hnd.projections[0].offset_mm.x, 40.0, 1e-9);
    hnd.isocenter_mm = p.g.isocenter_mm;
    expect_same_tracking(track_all(p, on_clock_of(p.g, hnd)), track_all(p, hnd));
}

}  // namespace
}  // namespace lt
