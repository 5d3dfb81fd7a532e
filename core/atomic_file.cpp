#include "core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/errors.h"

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
        std::error_code ec;
        fs::rename(tmp, path, ec);
        if (ec) throw OutputError(path, "cannot put the file in place (" + ec.message() + ")");
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
}

void write_text_atomically(const std::string& path, const std::string& contents) {
    write_atomically(path, [&](const std::string& tmp) {
        errno = 0;
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw OutputError(path, "cannot open for writing (" + last_system_error() + ")");
        out.write(contents.data(), std::streamsize(contents.size()));
        out.flush();
        if (!out) throw OutputError(path, "write failed (" + last_system_error() + ")");
    });
}

}  // namespace lt
