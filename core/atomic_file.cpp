#include "core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace lt {

namespace fs = std::filesystem;

std::string temporary_path_for(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    fs::path p(path);
    std::string stem = p.stem().string();
    std::string ext = p.extension().string();
    std::string name = stem + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ext;
    return (p.parent_path() / name).string();
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
    const std::string tmp = temporary_path_for(path);
    try {
        write(tmp);
        fs::rename(tmp, path);
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
}

void write_text_atomically(const std::string& path, const std::string& contents) {
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error(tmp + ": cannot open for writing");
        out.write(contents.data(), std::streamsize(contents.size()));
        out.flush();
        if (!out) throw std::runtime_error(tmp + ": write failed");
    });
}

}  // namespace lt
