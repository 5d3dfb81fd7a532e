// `lungtrack drr` end to end: files written equal the in-process reference, and bad
// requests exit 2 without writing anything.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io/geometry_json.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "renderer/attenuation.h"
#include "renderer/drr_cpu.h"
#include "renderer/scene.h"
#include "support/test_support.h"
#include "tests/renderer/drr_test_util.h"

namespace lt {
namespace {

namespace fs = std::filesystem;

struct Case {
    std::string dir, ct, label, geometry;
    VolumeF hu;
    VolumeU8 mask;
    CbctGeometry geo;
};

// Soft-tissue block with a lung region and a 4 mm tumour in it; two projections.
Case make_case(const std::string& name) {
    Case c;
    c.dir = test::scratch_dir(name);
    const GridGeometry g = test::centred_grid({30, 26, 20}, {1.0, 1.0, 1.5});
    c.hu = VolumeF(g, -1000.0f);
    c.mask = VolumeU8(g, 0);
    for (int k = 2; k < 18; ++k)
        for (int j = 2; j < 24; ++j)
            for (int i = 2; i < 28; ++i) {
                const glm::dvec3 x = g.index_to_world(glm::dvec3(i, j, k));
                float v = 20.0f;
                if (std::abs(x.x) < 9 && std::abs(x.y) < 8) v = (i + j) % 2 ? -820.0f : -780.0f;
                if (glm::length(x - glm::dvec3(1, -1, 0)) < 4.0) {
                    v = 40.0f;
                    c.mask.at(i, j, k) = 1;
                }
                c.hu.at(i, j, k) = v;
            }
    c.ct = c.dir + "/ct.mha";
    c.label = c.dir + "/tumor.mha";
    c.geometry = c.dir + "/geometry.json";
    write_metaimage(c.ct, c.hu, MetaElementType::Short, true);
    write_metaimage(c.label, c.mask, true);
    c.geo = test::small_cbct(40, 32, 1.2);
    for (int p = 0; p < 2; ++p) {
        ProjectionEntry e;
        e.file = "proj_" + std::to_string(p) + ".exr";
        e.angle_deg = p == 0 ? 0.0 : 63.5;
        e.time_s = 0.2 * p;
        c.geo.projections.push_back(e);
    }
    write_geometry_json(c.geometry, c.geo);
    return c;
}

void expect_same(const ImageF& a, const ImageF& b) {
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    for (std::size_t p = 0; p < a.px.size(); ++p)
        if (!(std::abs(a.px[p] - b.px[p]) <= 1e-6f * std::abs(b.px[p]) + 1e-7f))
            ADD_FAILURE() << "pixel " << p << ": " << a.px[p] << " vs " << b.px[p];
}

TEST(CmdDrr, WritesExrAndPngMatchingTheReference) {
    const Case c = make_case("cmd_drr_full");
    const std::string out = c.dir + "/out";
    const auto r = test::run_lungtrack("drr --ct " + c.ct + " --geometry " + c.geometry + " --out " + out);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    const MuVolume vol = make_mu_volume(hu_volume_to_mu(c.hu));
    for (int p = 0; p < 2; ++p) {
        const std::string base = out + "/drr_000" + std::to_string(p);
        ASSERT_TRUE(fs::exists(base + ".png"));
        const ImageF got = read_image_file(base + ".exr");
        const ImageF want = render_drr_cpu(vol, ViewGeometry::make(c.geo, std::size_t(p)));
        expect_same(got, want);
        EXPECT_GT(want.at(20, 16), 0.1f);
    }
    EXPECT_FALSE(fs::exists(out + "/drr_0002.exr"));
}

TEST(CmdDrr, TumourModesTrilinearRoiAndMuWater) {
    const Case c = make_case("cmd_drr_modes");
    const std::string out = c.dir + "/out";
    const auto r = test::run_lungtrack("drr --ct " + c.ct + " --geometry " + c.geometry + " --out " + out + " --tumor " +
                                       c.label + " --mode tumor-free --method trilinear --step-vox 0.5 --roi 5,4,20,10 "
                                       "--mu-water 0.02");
    ASSERT_EQ(r.exit_status, 0) << r.output;
    DrrOptions o;
    o.method = DrrMethod::Trilinear;
    o.step_vox = 0.5;
    o.roi = RectI{5, 4, 20, 10};
    const MuVolume vol = make_mu_volume(hu_volume_to_mu(make_tumor_free_hu(c.hu, c.mask), 0.02));
    expect_same(read_image_file(out + "/drr_0001.exr"), render_drr_cpu(vol, ViewGeometry::make(c.geo, std::size_t(1)), o));

    const std::string out2 = c.dir + "/only";
    ASSERT_EQ(test::run_lungtrack("drr --ct " + c.ct + " --geometry " + c.geometry + " --out " + out2 + " --tumor " +
                                  c.label + " --mode tumor-only")
                  .exit_status,
              0);
    const MuVolume only = make_mu_volume(hu_volume_to_mu(make_tumor_only_hu(c.hu, c.mask)));
    expect_same(read_image_file(out2 + "/drr_0000.exr"), render_drr_cpu(only, ViewGeometry::make(c.geo, std::size_t(0))));
}

// --backend gl runs the GL passes (llvmpipe here): exact and trilinear match the CPU reference,
// and the two-directional slices stay within 5 % of the CPU trilinear march (both interpolate;
// on this small, sharp-edged phantom the exact DRR differs from either by about 10 %).
TEST(CmdDrr, GlBackendMatchesCpuReference) {
    const Case c = make_case("cmd_drr_gl");
    const MuVolume vol = make_mu_volume(hu_volume_to_mu(c.hu));
    const std::string base = "drr --backend gl --ct " + c.ct + " --geometry " + c.geometry + " --out ";
    struct Variant {
        std::string args;
        DrrOptions cpu;
        double rel_rms_tol;
    };
    DrrOptions exact, tri;
    tri.method = DrrMethod::Trilinear;
    tri.step_vox = 0.5;
    const std::vector<Variant> variants = {{"--method exact", exact, 1e-4},
                                           {"--method trilinear --step-vox 0.5", tri, 1e-3},
                                           {"--method slices", tri, 0.05}};
    int n = 0;
    for (const Variant& v : variants) {
        SCOPED_TRACE(v.args);
        const std::string out = c.dir + "/out" + std::to_string(n++);
        const auto r = test::run_lungtrack(base + out + " " + v.args);
        ASSERT_EQ(r.exit_status, 0) << r.output;
        for (std::size_t p = 0; p < 2; ++p) {
            const ImageF gl = read_image_file(out + "/drr_000" + std::to_string(p) + ".exr");
            const ImageF cpu = render_drr_cpu(vol, ViewGeometry::make(c.geo, p), v.cpu);
            ASSERT_EQ(gl.width, cpu.width);
            ASSERT_EQ(gl.height, cpu.height);
            double diff2 = 0.0, ref2 = 0.0;
            for (std::size_t q = 0; q < cpu.px.size(); ++q) {
                diff2 += double(gl.px[q] - cpu.px[q]) * double(gl.px[q] - cpu.px[q]);
                ref2 += double(cpu.px[q]) * double(cpu.px[q]);
            }
            const double rel = std::sqrt(diff2 / ref2);
            if (!(rel < v.rel_rms_tol)) ADD_FAILURE() << "projection " << p << ": relative RMS " << rel;
        }
    }
}

TEST(CmdDrr, BadRequestsExit2AndWriteNothing) {
    const Case c = make_case("cmd_drr_bad");
    const std::string base = "drr --ct " + c.ct + " --geometry " + c.geometry + " --out " + c.dir + "/out";
    struct Bad {
        std::string args, message;
    };
    // A truncated CT.
    const std::string broken = c.dir + "/broken.mha";
    {
        fs::copy_file(c.ct, broken);
        fs::resize_file(broken, fs::file_size(broken) / 2);
    }
    // A label on another grid.
    const std::string other_label = c.dir + "/other.mha";
    write_metaimage(other_label, VolumeU8(test::centred_grid({5, 5, 5}, glm::dvec3(1.0)), 1), false);
    const std::vector<Bad> cases = {
        {base + " --backend cuda", "--backend"},
        {base + " --mode tumor-free", "needs --tumor"},
        {base + " --mode sideways --tumor " + c.label, "--mode"},
        {base + " --method slices", "--method slices"},
        {base + " --backend gl --method slices --step-vox 0.5", "--step-vox"},
        {base + " --method exact --step-vox 0.5", "--step-vox"},
        {base + " --method trilinear --step-vox 0", "--step-vox"},
        {base + " --roi 30,0,11,4", "--roi"},
        {base + " --mu-water -1", "--mu-water"},
        {"drr --ct " + broken + " --geometry " + c.geometry + " --out " + c.dir + "/out", "broken.mha"},
        {base + " --tumor " + other_label + " --mode tumor-only", "other.mha"},
        {"drr --ct " + c.ct + " --geometry " + c.dir + "/missing.json --out " + c.dir + "/out", "missing.json"},
    };
    for (const Bad& b : cases) {
        SCOPED_TRACE(b.args);
        const auto r = test::run_lungtrack(b.args);
        EXPECT_EQ(r.exit_status, 2) << r.output;
        EXPECT_NE(r.output.find(b.message), std::string::npos) << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "one-line message: " << r.output;
        EXPECT_FALSE(fs::exists(c.dir + "/out")) << "nothing written";
    }
}

// A write that fails (here a folder sits where the first DRR goes, or the folder is /proc, which
// refuses new files even to root) is an OutputError: exit status 3 and one line naming the file,
// not an internal error.
TEST(CmdDrr, WriteFailureIsOneLineNamingTheFileWithStatus3) {
    const Case c = make_case("cmd_drr_write_failure");
    const std::string out = c.dir + "/out";
    fs::create_directories(out + "/drr_0000.exr");
    for (const std::string& dir : {out, std::string("/proc/self")}) {
        SCOPED_TRACE(dir);
        const auto r = test::run_lungtrack("drr --ct " + c.ct + " --geometry " + c.geometry + " --out " + dir);
        EXPECT_EQ(r.exit_status, 3) << r.output;
        EXPECT_NE(r.output.find(dir + "/drr_0000.exr"), std::string::npos) << r.output;
        EXPECT_NE(r.output.find("cannot write"), std::string::npos) << r.output;
        EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "one line: " << r.output;
    }
    // Nothing half-written: the folder in the way holds nothing, no temporary is left beside it.
    EXPECT_TRUE(fs::is_empty(out + "/drr_0000.exr"));
    for (const auto& e : fs::directory_iterator(out))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace lt
