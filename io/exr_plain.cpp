#include "io/exr_plain.h"

#include <bit>
#include <cstdint>
#include <cstring>

#include "io/byte_reader.h"

namespace lt {

std::optional<ImageF> read_plain_exr(const std::string& path, const ExrLayout& layout, std::vector<std::uint8_t> head) {
    if (!layout.plain || std::endian::native != std::endian::little) return std::nullopt;
    const std::uint64_t w = std::uint64_t(layout.width), h = std::uint64_t(layout.height);
    const std::uint64_t row_bytes = 4 * w, chunk_bytes = 8 + row_bytes;  // y, size, then the row
    const std::uint64_t table = layout.header_bytes, first_chunk = table + 8 * h;
    const std::uint64_t file_bytes = first_chunk + h * chunk_bytes;  // widths and heights < 2^30: no overflow
    if (layout.file_bytes != file_bytes || head.size() > file_bytes) return std::nullopt;
    // The rest of the file after the bytes the header walk read.
    const std::vector<std::uint8_t> rest = read_file_range(path, head.size(), std::size_t(file_bytes - head.size()));
    head.insert(head.end(), rest.begin(), rest.end());
    if (head.size() != file_bytes) return std::nullopt;  // changed since it was walked
    ByteReader r(head, path);
    ImageF img(layout.width, layout.height);
    for (std::uint64_t y = 0; y < h; ++y) {
        const std::uint64_t at = first_chunk + y * chunk_bytes;
        r.seek(std::size_t(table + 8 * y), "line offset");
        if (r.u64("line offset") != at) return std::nullopt;
        r.seek(std::size_t(at), "scanline chunk");
        if (r.u32("chunk row") != y || r.u32("chunk size") != row_bytes) return std::nullopt;
        std::memcpy(img.px.data() + y * w, r.take(std::size_t(row_bytes), "scanline"), std::size_t(row_bytes));
    }
    return img;
}

}  // namespace lt
