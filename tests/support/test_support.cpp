#include "support/test_support.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>

namespace lt::test {

std::string scratch_dir(const std::string& name) {
    std::filesystem::path p = std::filesystem::path(LT_TEST_TMP) / name;
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p.string();
}

RunResult run_lungtrack(const std::string& args) {
    RunResult r;
    const std::string cmd = std::string(LT_BINARY) + " " + args + " 2>&1";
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
