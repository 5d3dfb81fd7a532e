#include "io/exr_plain.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <vector>

#include "io/byte_reader.h"

namespace lt {
namespace {

std::uint64_t le64(const std::uint8_t* p) {
    std::uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = v << 8 | p[i];
    return v;
}

std::uint32_t le32(const std::uint8_t* p) {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

}  // namespace

std::optional<ImageF> read_plain_exr(const std::string& path, const ExrLayout& layout) {
    if (!layout.plain || std::endian::native != std::endian::little) return std::nullopt;
    const std::uint64_t w = std::uint64_t(layout.width), h = std::uint64_t(layout.height);
    const std::uint64_t row_bytes = 4 * w, chunk_bytes = 8 + row_bytes;  // y, size, then the row
    const std::uint64_t table = layout.header_bytes, first_chunk = table + 8 * h;
    const std::uint64_t file_bytes = first_chunk + h * chunk_bytes;  // widths and heights < 2^30: no overflow
    std::error_code ec;
    if (std::filesystem::file_size(path, ec) != file_bytes || ec) return std::nullopt;
    const std::vector<std::uint8_t> b = read_file_bytes(path, std::size_t(file_bytes));
    if (b.size() != file_bytes) return std::nullopt;  // changed since it was sized
    ImageF img(layout.width, layout.height);
    for (std::uint64_t y = 0; y < h; ++y) {
        const std::uint64_t at = first_chunk + y * chunk_bytes;
        if (le64(b.data() + table + 8 * y) != at || le32(b.data() + at) != y || le32(b.data() + at + 4) != row_bytes)
            return std::nullopt;
        std::memcpy(img.px.data() + y * w, b.data() + at + 8, std::size_t(row_bytes));
    }
    return img;
}

}  // namespace lt
