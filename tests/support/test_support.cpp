#include "support/test_support.h"

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

namespace lt::test {

std::string scratch_dir(const std::string& name) {
    std::filesystem::path p = std::filesystem::path(LT_TEST_TMP) / name;
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p.string();
}


ImageF textured(int w, int h, double offset, double amplitude, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    ImageF img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double s = std::sin(0.21 * x) * std::cos(0.17 * y) + 0.6 * std::sin(0.05 * (x + 2 * y)) +
                             0.3 * noise(rng);
            img.at(x, y) = float(offset + amplitude * s);
        }
    return img;
}

CbctGeometry stack_geometry(int cols, int rows, int n, const std::string& stack_file) {
    CbctGeometry g;
    g.sad_mm = 1000;
    g.sid_mm = 1500;
    g.detector = DetectorSpec{cols, rows, 1.0, 1.0};
    for (int k = 0; k < n; ++k) {
        ProjectionEntry e;
        e.file = stack_file;
        e.index_in_file = k;
        e.angle_deg = 90.0 - 10.0 * k;
        e.time_s = 0.2 * k;
        g.projections.push_back(e);
    }
    return g;
}

RunResult run_lungtrack(const std::string& args) { return run_shell(std::string(LT_BINARY) + " " + args + " 2>&1"); }

RunResult run_lungtrack_windowed(const std::string& args) {
    // Sanitized runs (scripts/sanitizer-env): Mesa's DRI driver stays loaded until exit, so that
    // LeakSanitizer sees what it keeps from its globals (the driver is unloaded when the
    // window's display closes, and its blocks would be reported from an "<unknown module>").
    const char* preload = std::getenv("LT_SANITIZER_WINDOW_PRELOAD");
    const std::string program = (preload && *preload ? "LD_PRELOAD='" + std::string(preload) + "' " : std::string()) +
                                std::string(LT_BINARY) + " " + args + " 2>&1";
    const char* display = std::getenv("DISPLAY");
    if (display && *display) return run_shell(program);
    return run_shell("xvfb-run -a -s '-screen 0 1280x1024x24' env " + program);
}

RunResult run_shell(const std::string& cmd) {
    RunResult r;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buf;
    std::size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
    const int st = pclose(pipe);
    r.exit_status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

}  // namespace lt::test
