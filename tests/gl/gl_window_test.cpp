// The workstation's path: a GLFW window's GL 4.5 context, adopted, runs the same passes as the
// headless EGL context and gives the same numbers. Uses $DISPLAY, or starts a private Xvfb.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "core/errors.h"

#include "gl/gl_phantom.h"
#include "gl/gl_test_env.h"
#include "renderer/gl_drr.h"
#include "tracking/gl_ncc.h"

using namespace lt;

namespace {

// A private X server for this test process (only when no display is given).
class PrivateXvfb {
public:
    PrivateXvfb() {
        int fds[2];
        if (pipe(fds) != 0) return;
        pid_ = fork();
        if (pid_ == 0) {
            close(fds[0]);
            prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the test, even if Xlib exits it
            const int devnull = open("/dev/null", O_RDWR);
            if (devnull >= 0) {  // and never hold the test's output pipes open
                dup2(devnull, 0);
                dup2(devnull, 1);
                dup2(devnull, 2);
            }
            const std::string fd = std::to_string(fds[1]);
            execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "128x128x24", "-nolisten", "tcp", (char*)nullptr);
            _exit(127);
        }
        close(fds[1]);
        char buf[32] = {0};
        std::size_t n = 0;
        while (n < sizeof buf - 1) {  // the display number, then a newline
            const ssize_t r = read(fds[0], buf + n, 1);
            if (r <= 0 || buf[n] == '\n') break;
            ++n;
        }
        close(fds[0]);
        buf[n] = '\0';
        if (n > 0) display_ = std::string(":") + buf;
    }
    ~PrivateXvfb() {
        if (pid_ > 0) {
            kill(pid_, SIGTERM);
            waitpid(pid_, nullptr, 0);
        }
    }
    const std::string& display() const { return display_; }

private:
    pid_t pid_ = -1;
    std::string display_;
};

struct Results {
    ImageF drr;
    NccPeak peak;
    std::string renderer;
};

// The same small workload on whatever context is current.
Results run_passes(GlContext& ctx) {
    Results r;
    r.renderer = ctx.describe();
    const MuVolume vol = test::phantom_volume(32, 4.0);
    const CbctGeometry geo = test::small_geometry(64, 64);
    const ViewGeometry view = ViewGeometry::make(geo, 45.0);
    GlVolume gv(vol);
    GlDrr drr(ctx);
    r.drr = drr.raymarch(gv, view);
    GlNcc ncc(ctx);
    ncc.set_target(r.drr);
    ImageF templ(12, 10);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 12; ++x) templ.at(x, y) = r.drr.at(25 + x, 30 + y);
    r.peak = ncc.search(templ, RectI{}, 3.0, GlNccStrategy::Tiled);
    ctx.check("window workload");
    return r;
}

}  // namespace

TEST(GlWindow, GlfwContextRunsTheSamePasses) {
    std::unique_ptr<PrivateXvfb> xvfb;
    const char* env_display = std::getenv("DISPLAY");
    if (!env_display || !*env_display) {
        xvfb = std::make_unique<PrivateXvfb>();
        ASSERT_FALSE(xvfb->display().empty()) << "no DISPLAY and Xvfb could not be started";
        setenv("DISPLAY", xvfb->display().c_str(), 1);
    }
    test::gl().release_current();  // one current context per thread, across EGL and GLX
    ASSERT_EQ(glfwInit(), GLFW_TRUE) << "glfwInit failed on DISPLAY=" << std::getenv("DISPLAY");
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    set_glfw_hints_gl45(false);
    GLFWwindow* win = glfwCreateWindow(64, 64, "lungtrack GL test", nullptr, nullptr);
    if (!win) {
        glfwTerminate();
        FAIL() << "no GL 4.5 core window context";
    }
    glfwMakeContextCurrent(win);
    Results w;
    {
        auto ctx = GlContext::adopt_current("glfw");
        EXPECT_EQ(ctx->info().platform, "glfw");
        w = run_passes(*ctx);  // all GL objects die here, while the window's context is current
    }
    glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(win);
    glfwTerminate();
    if (xvfb) unsetenv("DISPLAY");

    const Results h = run_passes(test::gl());
    std::printf("[ GL ] window: %s\n[ GL ] headless: %s\n", w.renderer.c_str(), h.renderer.c_str());
    ASSERT_EQ(w.drr.px.size(), h.drr.px.size());
    double worst = 0.0, ref = 0.0;
    for (std::size_t i = 0; i < h.drr.px.size(); ++i) {
        worst = std::max(worst, std::abs(double(w.drr.px[i]) - h.drr.px[i]));
        ref = std::max(ref, double(h.drr.px[i]));
    }
    if (!(ref > 0.1 && worst <= 1e-6 * ref)) ADD_FAILURE() << "window and headless DRRs differ by " << worst;
    EXPECT_TRUE(w.peak.valid && h.peak.valid);
    EXPECT_EQ(w.peak.x, 25);
    EXPECT_EQ(w.peak.y, 30);
    EXPECT_EQ(w.peak.x, h.peak.x);
    EXPECT_EQ(w.peak.y, h.peak.y);
}

TEST(GlWindow, AdoptWithoutCurrentContextThrows) {
    // A thread with no current context: adopt_current must refuse, not crash.
    bool threw = false;
    std::thread t([&] {
        try {
            GlContext::adopt_current("none");
        } catch (const GlError&) {
            threw = true;
        }
    });
    t.join();
    EXPECT_TRUE(threw);
}
