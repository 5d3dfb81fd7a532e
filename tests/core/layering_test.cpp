// The folders' layering, read from the sources: libraries never include from app/ (the CLI and
// the window sit on top of them, never the reverse), and the CPU halves of renderer/ and
// tracking/ (lt_scene, lt_tracking) include no GL, so the CPU reference builds and links
// without GL, GLFW or OpenImageIO.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Include {
    std::string file, target;
    int line = 0;
};

// Every #include of every .h/.cpp directly in `folder` (relative to the source tree).
std::vector<Include> includes_in(const std::string& folder) {
    std::vector<Include> out;
    const fs::path dir = fs::path(LT_SOURCE_DIR) / folder;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string ext = e.path().extension().string();
        if (!e.is_regular_file() || (ext != ".h" && ext != ".cpp")) continue;
        std::ifstream in(e.path());
        std::string line;
        for (int n = 1; std::getline(in, line); ++n) {
            const auto p = line.find_first_not_of(" \t");
            if (p == std::string::npos || line.compare(p, 1, "#") != 0) continue;
            const auto inc = line.find("include", p);
            if (inc == std::string::npos) continue;
            const auto open = line.find_first_of("\"<", inc);
            const auto close = open == std::string::npos ? open : line.find_first_of("\">", open + 1);
            if (close == std::string::npos) continue;
            out.push_back({folder + "/" + e.path().filename().string(), line.substr(open + 1, close - open - 1), n});
        }
    }
    return out;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TEST(Layering, TheSourceTreeIsWhereTheTestLooks) {
    // Guards the other tests against passing vacuously on an empty or wrong folder.
    EXPECT_FALSE(includes_in("core").empty());
    EXPECT_FALSE(includes_in("tracking").empty());
}

TEST(Layering, NoLibraryIncludesFromApp) {
    for (const char* folder : {"core", "io", "renderer", "sim", "tracking"})
        for (const Include& i : includes_in(folder))
            EXPECT_FALSE(starts_with(i.target, "app/")) << i.file << ":" << i.line << " includes " << i.target;
}

TEST(Layering, CoreIncludesOnlyCore) {
    for (const Include& i : includes_in("core"))
        for (const char* other : {"io/", "renderer/", "sim/", "tracking/", "app/"})
            EXPECT_FALSE(starts_with(i.target, other)) << i.file << ":" << i.line << " includes " << i.target;
}

// The GL halves: renderer/gl_*, tracking/gl_* and the backend factory (which makes
// either backend). Everything else in those folders is CPU-only.
bool is_gl_half(const std::string& file) {
    const std::string name = fs::path(file).filename().string();
    return starts_with(name, "gl_") || starts_with(name, "backend_factory.");
}

TEST(Layering, CpuReferenceIncludesNoGl) {
    for (const char* folder : {"renderer", "tracking", "io", "sim"})
        for (const Include& i : includes_in(folder)) {
            if (is_gl_half(i.file)) continue;
            for (const char* gl : {"renderer/gl_", "renderer/ui_", "tracking/gl_", "tracking/backend_factory", "GL/",
                                   "GLFW/", "EGL/", "OpenImageIO/"}) {
                // io/ reads images with OpenImageIO in its sources, never in a header others include.
                if (std::string(folder) == "io" && std::string(gl) == "OpenImageIO/" &&
                    fs::path(i.file).extension() == ".cpp")
                    continue;
                EXPECT_FALSE(starts_with(i.target, gl)) << i.file << ":" << i.line << " includes " << i.target;
            }
        }
}

}  // namespace
