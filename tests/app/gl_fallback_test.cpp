// Faults (#17 item 5): a GL context that cannot be created. `--backend auto` (track, drr, demo)
// and the view's default fall back to the CPU with a one-line notice; `--backend gl` fails in
// one line (status 4). LT_GL_DISABLE=1 refuses GL compute as a machine without OpenGL 4.5 would
// (renderer/gl_context.h); without it, auto takes GL (llvmpipe here).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <stdlib.h>
#include <unistd.h>

#include "app/workstation_tracking.h"
#include "io/geometry_json.h"
#include "io/metaimage.h"
#include "renderer/gl_context.h"
#include "renderer/scene.h"
#include "support/test_support.h"

namespace lt {
namespace {

namespace fs = std::filesystem;

// A 4-projection small phantom, once per test process.
const std::string& phantom() {
    static const std::string dir = [] {
        const std::string d = test::scratch_dir("gl_fallback_phantom_" + std::to_string(getpid()));
        const auto r = test::run_lungtrack("synth --preset small --projections 4 --out " + d);
        if (r.exit_status != 0) ADD_FAILURE() << r.output;
        return d;
    }();
    return dir;
}

std::string inputs() {
    const std::string& d = phantom();
    return " --ct " + d + "/ct.mha --tumor " + d + "/tumor.mha --geometry " + d + "/geometry.json";
}

std::size_t count(const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
}

std::string backend_recorded(const std::string& out) {
    std::ifstream f(out + "/summary.json");
    std::stringstream ss;
    ss << f.rdbuf();
    return nlohmann::json::parse(ss.str())["settings"]["backend"].get<std::string>();
}

// Sets LT_GL_DISABLE for the scope (the child lungtrack inherits it).
struct GlDisabled {
    GlDisabled() { ::setenv("LT_GL_DISABLE", "1", 1); }
    ~GlDisabled() { ::unsetenv("LT_GL_DISABLE"); }
};

TEST(GlFallback, TrackAutoFallsBackToTheCpuWithOneNoticeAndGlFailsInOneLine) {
    const std::string dir = test::scratch_dir("gl_fallback_track");
    {
        GlDisabled off;
        const auto a = test::run_lungtrack("track" + inputs() + " --out " + dir + "/auto --backend auto --quiet");
        ASSERT_EQ(a.exit_status, 0) << a.output;
        EXPECT_EQ(count(a.output, "note: no GL"), 1u) << a.output;
        const auto at = a.output.find("lungtrack track: note: no GL (");
        ASSERT_NE(at, std::string::npos) << a.output;
        const std::string line = a.output.substr(at, a.output.find('\n', at) - at);
        EXPECT_NE(line.find("LT_GL_DISABLE"), std::string::npos) << line;
        EXPECT_NE(line.find("running on the CPU"), std::string::npos) << line;
        EXPECT_EQ(backend_recorded(dir + "/auto"), "cpu");

        const auto g = test::run_lungtrack("track" + inputs() + " --out " + dir + "/gl --backend gl --quiet");
        EXPECT_EQ(g.exit_status, 4) << g.output;
        // One line says it, before the setup registration's work (no `setup pose:` line) and
        // before the results folder is made.
        EXPECT_EQ(count(g.output, "GL error"), 1u) << g.output;
        EXPECT_EQ(g.output.find("setup pose:"), std::string::npos) << g.output;
        EXPECT_FALSE(fs::exists(dir + "/gl"));
        const auto ge = g.output.find("lungtrack track: GL error: ");
        ASSERT_NE(ge, std::string::npos) << g.output;
        EXPECT_NE(g.output.find("LT_GL_DISABLE", ge), std::string::npos) << g.output;
        EXPECT_FALSE(fs::exists(dir + "/gl/track.csv"));
        EXPECT_FALSE(fs::exists(dir + "/gl/summary.json"));

        const auto d = test::run_lungtrack("drr" + inputs() + " --out " + dir + "/drr --backend auto");
        ASSERT_EQ(d.exit_status, 0) << d.output;
        EXPECT_EQ(count(d.output, "lungtrack drr: note: no GL ("), 1u) << d.output;
        EXPECT_TRUE(fs::exists(dir + "/drr/drr_0003.exr")) << d.output;
    }
    // GL where it can run: llvmpipe here.
    const auto a = test::run_lungtrack("track" + inputs() + " --out " + dir + "/auto_gl --backend auto --quiet");
    ASSERT_EQ(a.exit_status, 0) << a.output;
    EXPECT_EQ(a.output.find("note: no GL"), std::string::npos) << a.output;
    EXPECT_EQ(backend_recorded(dir + "/auto_gl"), "gl");
    const auto bad = test::run_lungtrack("track" + inputs() + " --out " + dir + "/bad --backend vulkan");
    EXPECT_EQ(bad.exit_status, 2) << bad.output;
    EXPECT_NE(bad.output.find("cpu, gl or auto"), std::string::npos) << bad.output;
}

// The view's tracker: in the window's context unless the GL backend cannot be made there; then
// a CPU thread with a notice (the view's default), or the run fails (--backend gl).
TEST(GlFallback, BackgroundTrackerFallsBackToACpuThreadUnlessGlIsRequired) {
    const CbctGeometry g = read_geometry_json(phantom() + "/geometry.json");
    const VolumeF ct = read_ct_hu(phantom() + "/ct.mha");
    const Scene scene = make_scene(ct, read_label(phantom() + "/tumor.mha", ct.grid));
    const auto gl = GlContext::create_headless();  // made before GL compute is refused
    GlDisabled off;
    auto wait = [](BackgroundTracker& t) {
        for (int k = 0; k < 6000 && t.running(); ++k) {
            t.step(0.05);
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return !t.running();
    };
    {
        BackgroundTracker t(scene, g, gl.get(), false);
        ::testing::internal::CaptureStderr();
        t.start(0, TrackerOptions{});
        const std::string err = ::testing::internal::GetCapturedStderr();
        EXPECT_EQ(count(err, "\n"), 1u) << err;
        EXPECT_NE(err.find("note:"), std::string::npos) << err;
        EXPECT_NE(err.find("LT_GL_DISABLE"), std::string::npos) << err;
        EXPECT_FALSE(t.on_gl());
        ASSERT_TRUE(wait(t));
        EXPECT_EQ(t.error(), "");
        EXPECT_EQ(t.take_new_rows().size(), g.projections.size());
    }
    {
        BackgroundTracker t(scene, g, gl.get(), true);
        t.start(0, TrackerOptions{});
        ASSERT_TRUE(wait(t));
        EXPECT_NE(t.error().find("LT_GL_DISABLE"), std::string::npos) << t.error();
        EXPECT_TRUE(t.take_new_rows().empty());
    }
}

}  // namespace
}  // namespace lt
