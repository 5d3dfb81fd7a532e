// `lungtrack view` end to end: a real GLFW window with a GL 4.5 context (Xvfb + llvmpipe),
// driven by --script, checked through annotations.json and screenshot pixels.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>
#include <OpenImageIO/imageio.h>

#include "app/workstation.h"
#include "core/geometry.h"
#include "core/volume.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "support/test_support.h"

namespace lt {
namespace {

constexpr int kRows = 6, kCols = 64, kDetRows = 48;
constexpr int kWinW = 800, kWinH = 600;

// geometry.json + a 3D MetaImage stack of ramps + track.csv + groundtruth.csv.
struct Fixture {
    std::string dir;
    explicit Fixture(const std::string& name) : dir(test::scratch_dir(name)) {
        VolumeF stack;
        stack.grid.size = {kCols, kDetRows, kRows};
        stack.voxels.resize(stack.grid.voxel_count());
        for (int k = 0; k < kRows; ++k)
            for (int y = 0; y < kDetRows; ++y)
                for (int x = 0; x < kCols; ++x) stack.at(x, y, k) = 0.02f * float(x);
        write_metaimage(dir + "/proj.mha", stack, MetaElementType::Float, false);
        const CbctGeometry g = test::stack_geometry(kCols, kDetRows, kRows, "proj.mha");
        std::vector<GroundTruthRow> truth;
        std::ostringstream csv;
        csv << test::kTrackCsvHeader;
        for (int k = 0; k < kRows; ++k) {
            const ProjectionEntry& e = g.projections[std::size_t(k)];
            csv << k << "," << e.angle_deg << "," << 25 + k << ",20,0.9,0.8,ok,8,6,40,30," << second_x(k) << ",16,10,8\n";
            GroundTruthRow t;
            t.index = k;
            t.angle_deg = e.angle_deg;
            t.time_s = e.time_s;
            t.u_px = 25 + k;
            t.v_px = 20;
            truth.push_back(t);
        }
        write_geometry_json(dir + "/geometry.json", g);
        write_groundtruth_csv(dir + "/groundtruth.csv", truth);
        std::ofstream(dir + "/track.csv") << csv.str();
    }
    static int second_x(int k) { return 12 + 5 * k; }
    std::string script(const std::string& text) const {
        const std::string p = dir + "/script.txt";
        std::ofstream(p) << text;
        return p;
    }
    test::RunResult view(const std::string& extra) const {
        return test::run_lungtrack_windowed("view --geometry " + dir + "/geometry.json --results " + dir +
                                            " --groundtruth " + dir + "/groundtruth.csv --width " + std::to_string(kWinW) +
                                            " --height " + std::to_string(kWinH) + " " + extra);
    }
    nlohmann::json annotations() const {
        std::ifstream in(dir + "/annotations.json");
        return nlohmann::json::parse(in);
    }
};

struct Shot {
    int w = 0, h = 0;
    std::vector<unsigned char> px;
    const unsigned char* at(int x, int y) const { return &px[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 4]; }
    bool is(int x, int y, ui::Color c) const {
        const unsigned char* p = at(x, y);
        return p[0] == c.r && p[1] == c.g && p[2] == c.b;
    }
};

Shot read_png(const std::string& path) {
    Shot s;
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        ADD_FAILURE() << "cannot read " << path << ": " << OIIO::geterror();
        return s;
    }
    s.w = in->spec().width;
    s.h = in->spec().height;
    s.px.resize(std::size_t(s.w) * std::size_t(s.h) * 4);
    in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, s.px.data());
    return s;
}

std::vector<int> marked_indices(const nlohmann::json& j) {
    std::vector<int> v;
    for (const auto& m : j["misses"]) v.push_back(m["index"].get<int>());
    return v;
}

TEST(ViewWindow, ScriptMarksMissesAndScreenshotsShowTheOverlays) {
    const Fixture f("view_window_script");
    const std::string a = f.dir + "/a.png", b = f.dir + "/b.png";
    const auto r = f.view("--script " + f.script("wait_frames 2\nscreenshot " + a +
                                                 "\nkey RIGHT\nkey RIGHT\nkey M\nscreenshot " + b +
                                                 "\nkey END\nkey M\nkey LEFT\nkey M\nkey M\nquit\n"));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_EQ(marked_indices(f.annotations()), (std::vector<int>{2, 5}));
    // The UI frame time is reported (not asserted).
    EXPECT_TRUE(std::regex_search(r.output, std::regex("UI build median [0-9.]+ ms"))) << r.output;
    std::printf("%s", r.output.c_str());

    const WorkstationLayout L = WorkstationLayout::compute(kWinW, kWinH, 1, kCols, kDetRows);
    const Shot sa = read_png(a), sb = read_png(b);
    ASSERT_EQ(sa.w, kWinW);
    ASSERT_EQ(sa.h, kWinH);
    ASSERT_EQ(sb.w, kWinW);
    // Row 0: the tumour box's top edge (2 px) is yellow along its middle, the matching window's
    // left edge cyan, and nothing yellow where row 2's box will be.
    const ui::Rect t0 = L.to_screen(RectI{Fixture::second_x(0), 16, 10, 8});
    const ui::Rect t2 = L.to_screen(RectI{Fixture::second_x(2), 16, 10, 8});
    const ui::Rect w0 = L.to_screen(RectI{8, 6, 40, 30});
    EXPECT_TRUE(sa.is(t0.x + t0.w / 2, t0.y, palette::kTumorBox));
    EXPECT_TRUE(sa.is(t0.x + t0.w / 2, t0.y + 1, palette::kTumorBox));
    EXPECT_TRUE(sa.is(w0.x, w0.y + w0.h / 2, palette::kMatchingWindow));
    EXPECT_FALSE(sa.is(t2.x + t2.w - 3, t2.y, palette::kTumorBox));
    // Row 2 after two RIGHTs: its box moved, and the image has the red "marked" frame.
    EXPECT_TRUE(sb.is(t2.x + t2.w - 3, t2.y, palette::kTumorBox));
    const ui::Rect ir = L.image_rect;
    EXPECT_FALSE(sa.is(ir.x + 1, ir.y + ir.h / 2, palette::kMarkedMiss));
    EXPECT_TRUE(sb.is(ir.x + 1, ir.y + ir.h / 2, palette::kMarkedMiss));
    // The projection is shown with window/level: a left-to-right ramp gets brighter.
    const int y = ir.y + ir.h - 8;
    const unsigned char* dark = sa.at(ir.x + ir.w / 8, y);
    const unsigned char* bright = sa.at(ir.x + ir.w * 7 / 8, y);
    EXPECT_LT(int(dark[0]) + 40, int(bright[0]));
    EXPECT_EQ(dark[0], dark[1]);  // grey
}

TEST(ViewWindow, MarksAreReloadedAndExtendedOnReopen) {
    const Fixture f("view_window_reopen");
    ASSERT_EQ(f.view("--script " + f.script("key RIGHT\nkey M\n")).exit_status, 0);
    EXPECT_EQ(marked_indices(f.annotations()), (std::vector<int>{1}));
    const auto r = f.view("--script " + f.script("key END\nkey M\n"));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_EQ(marked_indices(f.annotations()), (std::vector<int>{1, 5}));
}

TEST(ViewWindow, CorruptAnnotationsStopTheViewAndAreKept) {
    const Fixture f("view_window_corrupt");
    const std::string garbage = "{\"misses\": [{\"index\": 1}, ";
    std::ofstream(f.dir + "/annotations.json") << garbage;
    const auto r = f.view("--script " + f.script("key M\n"));
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_NE(r.output.find("annotations.json"), std::string::npos) << r.output;
    std::ifstream in(f.dir + "/annotations.json");
    const std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(after, garbage);
}

TEST(ViewWindow, BadScriptAndBadTrackCsvAreInputErrors) {
    const Fixture f("view_window_bad");
    auto r = f.view("--script " + f.script("key RIGHT\nfly 3\n"));
    EXPECT_EQ(r.exit_status, 2);
    EXPECT_NE(r.output.find("line 2: unknown command 'fly'"), std::string::npos) << r.output;
    std::ofstream(f.dir + "/track.csv") << "index,angle_deg\n0,90\n";
    r = f.view("--script " + f.script("quit\n"));
    EXPECT_EQ(r.exit_status, 2);
    EXPECT_NE(r.output.find("lacks column 'u_px'"), std::string::npos) << r.output;
}

TEST(ViewWindow, UiScaleTwoDoublesTheChromeAndKeepsOverlaysOnTheDetector) {
    const Fixture f("view_window_scale2");
    const auto r = f.view("--ui-scale 2 --script " + f.script("screenshot " + f.dir + "/s2.png\n"));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("(scale 2)"), std::string::npos) << r.output;
    const Shot s = read_png(f.dir + "/s2.png");
    ASSERT_EQ(s.w, kWinW);
    const WorkstationLayout L = WorkstationLayout::compute(kWinW, kWinH, 2, kCols, kDetRows);
    EXPECT_EQ(L.header.h, 52);
    const ui::Rect t0 = L.to_screen(RectI{Fixture::second_x(0), 16, 10, 8});
    for (int dy = 0; dy < 4; ++dy) EXPECT_TRUE(s.is(t0.x + t0.w / 2, t0.y + dy, palette::kTumorBox)) << dy;  // 2 px x 2
    EXPECT_FALSE(s.is(t0.x + t0.w / 2, t0.y + 4, palette::kTumorBox));
}

TEST(ViewWindow, ScreenshotOptionSavesAFrameWithoutAScript) {
    const Fixture f("view_window_shot");
    const auto r = f.view("--screenshot " + f.dir + "/s.png");
    ASSERT_EQ(r.exit_status, 0) << r.output;
    const Shot s = read_png(f.dir + "/s.png");
    EXPECT_EQ(s.w, kWinW);
    EXPECT_EQ(s.h, kWinH);
}

}  // namespace
}  // namespace lt

#include "io/projection_io.h"

namespace lt {
namespace {

TEST(ViewWindow, ExportKeyWritesTheFrameAndTheProjectionAsFloat) {
    // A results path longer than any small fixed buffer (an export once truncated "0001" to "000"
    // when the path reached 64 characters).
    const Fixture f("view_window_export_to_a_results_folder_with_a_long_name_" + std::string(150, 'x'));
    ASSERT_GT(f.dir.size(), 200u);
    const auto r = f.view("--script " + f.script("key RIGHT\nkey E\nwait_frames 1\n"));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    const Shot s = read_png(f.dir + "/export/0001_view.png");
    EXPECT_EQ(s.w, kWinW);
    EXPECT_EQ(s.h, kWinH);
    // The float projection round-trips: the fixture's ramp 0.02 * x, exactly.
    const ImageF p = read_image_file(f.dir + "/export/0001_projection.exr");
    ASSERT_EQ(p.width, kCols);
    ASSERT_EQ(p.height, kDetRows);
    for (int x : {0, 17, 63})
        if (!(std::fabs(p.at(x, 5) - 0.02f * float(x)) < 1e-6f)) ADD_FAILURE() << x << ": " << p.at(x, 5);
}

}  // namespace
}  // namespace lt
