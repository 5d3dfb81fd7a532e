#include "fuzz_support.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace lt::fuzz {

namespace {

void write_file(const std::string& path, const uint8_t* data, size_t size) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw std::runtime_error(path + ": cannot write the fuzz input");
    if (size > 0 && std::fwrite(data, 1, size, f) != size) {
        std::fclose(f);
        throw std::runtime_error(path + ": cannot write the fuzz input");
    }
    std::fclose(f);
}

// One folder per fuzzer process (several may run at once). The pid is padded to a fixed width: the
// paths reach the readers' messages, and a path one digit longer is other coverage (loops over its
// characters), so CI's seeded run would take another course on a machine whose pids are longer.
// Emptied on first use: an earlier process with the same pid may have left files there, which
// the scan-folder readers would list.
std::filesystem::path process_dir() {
    static const std::filesystem::path dir = [] {
        std::string pid = std::to_string(::getpid());
        pid.insert(0, pid.size() < 10 ? 10 - pid.size() : 0, '0');
        const auto d = std::filesystem::temp_directory_path() / ("lt-fuzz-" + pid);
        std::filesystem::remove_all(d);
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

}  // namespace

std::string write_input(const uint8_t* data, size_t size, const std::string& suffix) {
    const auto dir = process_dir();
    const std::string path = (dir / ("input" + suffix)).string();
    write_file(path, data, size);
    return path;
}

std::string companion_dir(const std::string& name) {
    namespace fs = std::filesystem;
    static std::string made;  // one per process: the fuzzer calls in one thread
    if (!made.empty()) return made;
    const fs::path dir = process_dir() / name;
    fs::create_directories(dir);
    for (const auto& e : fs::directory_iterator(fs::path(LT_FUZZ_DIR) / "companions" / name))
        fs::copy_file(e.path(), dir / e.path().filename(), fs::copy_options::overwrite_existing);
    made = dir.string();
    return made;
}

std::string write_into_companions(const std::string& companions, const std::string& file_name, const uint8_t* data,
                                  size_t size) {
    // Written in place, not copied: copy_file (sendfile) fails with EINTR when libFuzzer's
    // timer signal lands during the copy, which ended a run of fuzz_xvi_frames as a "crash".
    const std::string dir = companion_dir(companions);
    write_file((std::filesystem::path(dir) / file_name).string(), data, size);
    return dir;
}

}  // namespace lt::fuzz
