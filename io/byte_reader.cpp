#include "io/byte_reader.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace lt {

std::vector<std::uint8_t> read_file_bytes(const std::string& path, std::size_t max_bytes) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "cannot open file (missing or not a regular file)");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read its size");
    if (size > max_bytes)
        throw InputError(path, "file of " + std::to_string(size) + " bytes is over the memory cap of " + std::to_string(max_bytes));
    std::vector<std::uint8_t> data(static_cast<std::size_t>(size));
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path, "cannot open file");
    if (size > 0 && !f.read(reinterpret_cast<char*>(data.data()), std::streamsize(size)))
        throw InputError(path, "read failed after " + std::to_string(f.gcount()) + " of " + std::to_string(size) + " bytes");
    return data;
}

std::vector<std::uint8_t> read_file_range(const std::string& path, std::size_t offset, std::size_t n) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path, "cannot open file (missing or not a regular file)");
    f.seekg(std::streamoff(offset));
    std::vector<std::uint8_t> data(n);
    f.read(reinterpret_cast<char*>(data.data()), std::streamsize(n));
    data.resize(std::size_t(std::max<std::streamsize>(0, f.gcount())));
    return data;
}

}  // namespace lt
