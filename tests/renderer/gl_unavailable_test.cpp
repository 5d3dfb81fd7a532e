// Faults (#17 item 4): a GL context that cannot be created. LT_GL_DISABLE makes
// GlContext::create_headless fail as on a machine without GL; `--backend gl` then fails with
// one line and status 4 (GL unavailable: app/exit_status.h), writing nothing, while the default
// CPU path is unaffected.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include <stdlib.h>

#include "io/geometry_json.h"
#include "io/metaimage.h"
#include "support/test_support.h"
#include "tests/renderer/drr_test_util.h"

namespace lt {
namespace {

namespace fs = std::filesystem;

TEST(GlUnavailable, BackendGlFailsInOneLineAndCpuStillWorks) {
    const std::string dir = test::scratch_dir("gl_unavailable");
    const GridGeometry grid = test::centred_grid({12, 10, 8}, {2.0, 2.0, 2.0});
    write_metaimage(dir + "/ct.mha", VolumeF(grid, 0.0f), MetaElementType::Short, false);
    CbctGeometry g = test::small_cbct(16, 12, 2.0);
    ProjectionEntry e;
    e.file = "p.exr";
    g.projections.push_back(e);
    write_geometry_json(dir + "/geometry.json", g);
    const std::string inputs = " --ct " + dir + "/ct.mha --geometry " + dir + "/geometry.json";

    ::setenv("LT_GL_DISABLE", "1", 1);  // the child lungtrack inherits it
    const auto gl = test::run_lungtrack("drr" + inputs + " --out " + dir + "/gl --backend gl");
    EXPECT_EQ(gl.exit_status, 4) << gl.output;
    EXPECT_EQ(std::count(gl.output.begin(), gl.output.end(), '\n'), 1) << gl.output;
    EXPECT_NE(gl.output.find("GL"), std::string::npos) << gl.output;
    EXPECT_NE(gl.output.find("LT_GL_DISABLE"), std::string::npos) << gl.output;
    EXPECT_TRUE(!fs::exists(dir + "/gl") || fs::is_empty(dir + "/gl"));

    const auto cpu = test::run_lungtrack("drr" + inputs + " --out " + dir + "/cpu");
    ::unsetenv("LT_GL_DISABLE");
    EXPECT_EQ(cpu.exit_status, 0) << cpu.output;
    EXPECT_TRUE(fs::exists(dir + "/cpu/drr_0000.exr")) << cpu.output;
}

}  // namespace
}  // namespace lt
