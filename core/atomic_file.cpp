#include "core/atomic_file.h"

#include <fcntl.h>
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

namespace {

// The data reach the disk before the rename makes them the file: without it a power cut after
// the rename can leave `path` empty or short on filesystems that reorder (ext4 delalloc, xfs).
void sync_file(const std::string& file, const std::string& path_for_errors) {
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw OutputError(path_for_errors, "cannot reopen to flush it to disk (" + last_system_error() + ")");
    const bool ok = ::fsync(fd) == 0;
    const std::string why = ok ? std::string() : last_system_error();
    ::close(fd);
    if (!ok) throw OutputError(path_for_errors, "cannot flush to disk (" + why + ")");
}

// The rename itself is durable once the folder's entry is on disk; failing to sync the folder
// (some filesystems refuse fsync on directories) leaves a complete file, so it is not an error.
void sync_folder_of(const std::string& path) {
    const fs::path dir = fs::path(path).parent_path();
    const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

}  // namespace

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
    const std::string tmp = temporary_path_for(path);
    try {
        write(tmp);
        sync_file(tmp, path);
        std::error_code ec;
        fs::rename(tmp, path, ec);
        if (ec) throw OutputError(path, "cannot put the file in place (" + ec.message() + ")");
        sync_folder_of(path);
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

void create_output_folder(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (fs::is_directory(dir)) return;
    throw OutputError(dir, "cannot create the folder: " + (ec ? ec.message() : std::string("something else is in the way")));
}

}  // namespace lt
