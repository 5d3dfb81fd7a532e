// Golden screenshot of the workstation on a small fixed series, compared OpenImageIO-idiff
// style: a pixel fails when a channel differs by more than kFailThreshold; the test fails when
// more than kFailFraction of the pixels fail or any differs by more than kHardFail. The fixture
// is drawn at frame 0 (no timings on screen), so the frame is deterministic on llvmpipe.
// Regenerate after a deliberate UI change: LT_UPDATE_GOLDENS=1 test_app --gtest_filter=ViewGolden*
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <OpenImageIO/imageio.h>

#include "app/ui/rgba_image.h"
#include "core/geometry.h"
#include "core/volume.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "support/test_support.h"

namespace lt {
namespace {

constexpr double kFailThreshold = 0.10;  // per channel, of full scale
constexpr double kFailFraction = 0.005;  // of all pixels
constexpr double kHardFail = 0.75;       // no pixel may be further off than this

std::vector<unsigned char> read_rgba(const std::string& path, int& w, int& h) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return {};
    w = in->spec().width;
    h = in->spec().height;
    std::vector<unsigned char> px(std::size_t(w) * std::size_t(h) * 4);
    in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, px.data());
    return px;
}

TEST(ViewGolden, FixtureFrameMatchesTheGolden) {
    const std::string dir = test::scratch_dir("view_golden");
    // 6 projections 64x48: a diagonal ramp with a brighter "tumour" disc that moves by 2 px a frame.
    VolumeF stack;
    stack.grid.size = {64, 48, 6};
    stack.voxels.assign(stack.grid.voxel_count(), 0.f);
    for (int k = 0; k < 6; ++k)
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 64; ++x) {
                const float d2 = float((x - 25 - 2 * k) * (x - 25 - 2 * k) + (y - 20) * (y - 20));
                stack.at(x, y, k) = 0.01f * float(x + y) + (d2 < 16.f ? 0.4f : 0.f);
            }
    write_metaimage(dir + "/proj.mha", stack, MetaElementType::Float, false);
    const CbctGeometry g = test::stack_geometry(64, 48, 6, "proj.mha");
    std::vector<GroundTruthRow> truth;
    std::ofstream csv(dir + "/track.csv");
    csv << test::kTrackCsvHeader;
    for (int k = 0; k < 6; ++k) {
        const ProjectionEntry& e = g.projections[std::size_t(k)];
        csv << k << "," << e.angle_deg << "," << 25 + 2 * k << ",20,0.95,0.9,ok," << 12 + 2 * k << ",8,30,24," << 20 + 2 * k
            << ",15,11,11\n";
        GroundTruthRow t;
        t.index = k;
        t.angle_deg = e.angle_deg;
        t.u_px = 25 + 2 * k + (k == 4 ? 6 : 0.5);
        t.v_px = 20.5;
        truth.push_back(t);
    }
    csv.close();
    write_geometry_json(dir + "/geometry.json", g);
    write_groundtruth_csv(dir + "/groundtruth.csv", truth);
    std::ofstream(dir + "/annotations.json") << R"({"misses": [{"index": 0, "note": "golden"}]})";
    std::ofstream(dir + "/script.txt") << "screenshot " << dir << "/frame.png\n";

    const std::string args = "view --geometry " + dir + "/geometry.json --results " + dir + " --groundtruth " + dir +
                             "/groundtruth.csv --width 800 --height 600 --script " + dir + "/script.txt";
    const int rc = test::run_lungtrack_windowed(args).exit_status;
    ASSERT_EQ(rc, 0);

    const std::string golden = std::string(LT_SOURCE_DIR) + "/assets/goldens/view_fixture_800x600.png";
    if (const char* upd = std::getenv("LT_UPDATE_GOLDENS"); upd && std::string(upd) == "1") {
        std::filesystem::create_directories(std::filesystem::path(golden).parent_path());
        std::filesystem::copy_file(dir + "/frame.png", golden, std::filesystem::copy_options::overwrite_existing);
        std::printf("updated %s\n", golden.c_str());
    }
    int gw = 0, gh = 0, fw = 0, fh = 0;
    const auto want = read_rgba(golden, gw, gh), got = read_rgba(dir + "/frame.png", fw, fh);
    ASSERT_FALSE(want.empty()) << "missing golden " << golden;
    ASSERT_EQ(fw, gw);
    ASSERT_EQ(fh, gh);
    std::size_t failing = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < want.size(); i += 4) {
        double d = 0.0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(double(want[i + c]) - double(got[i + c])) / 255.0);
        worst = std::max(worst, d);
        failing += d > kFailThreshold;
    }
    const double fraction = double(failing) / double(want.size() / 4);
    std::printf("golden: %zu pixels over %.2f (%.4f%%), worst %.3f\n", failing, kFailThreshold, 100.0 * fraction, worst);
    if (!(fraction <= kFailFraction)) ADD_FAILURE() << 100.0 * fraction << "% of pixels differ by more than " << kFailThreshold;
    if (!(worst <= kHardFail)) ADD_FAILURE() << "a pixel differs by " << worst;
}

}  // namespace
}  // namespace lt
