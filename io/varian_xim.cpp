#include "io/varian_xim.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/printable.h"
#include "io/byte_reader.h"
#include "io/varian_hnd.h"

namespace lt {

std::optional<double> XimFrame::number(const std::string& name) const {
    const auto it = properties.find(name);
    if (it == properties.end() || it->second.numbers.size() != 1) return std::nullopt;
    return it->second.numbers[0];
}

namespace {

// The histogram and the properties, from r's position to the end of the file.
void read_properties(ByteReader& r, XimFrame& f) {
    const std::int32_t bins = r.i32("histogram size");
    if (bins < 0) r.fail("negative histogram size");
    r.take(std::size_t(bins) * 4, "the histogram");
    const std::int32_t nprops = r.i32("property count");
    if (nprops < 0 || std::size_t(nprops) > r.remaining()) r.fail("property count " + std::to_string(nprops) + " is absurd");
    for (std::int32_t i = 0; i < nprops; ++i) {
        const std::int32_t len = r.i32("a property name length");
        if (len <= 0 || len > 256) r.fail("property name length " + std::to_string(len) + " (expected 1..256)");
        std::string name = r.chars(std::size_t(len), "a property name");
        XimProperty p;
        p.type = r.i32("a property type");
        switch (p.type) {
            case 0: p.numbers.push_back(double(r.i32("an integer property"))); break;
            case 1: p.numbers.push_back(r.f64("a double property")); break;
            case 2: {
                const std::int32_t sl = r.i32("a string property length");
                if (sl < 0) r.fail("negative string length in property " + excerpt(name));
                p.text = r.chars(std::size_t(sl), "a string property");
                break;
            }
            case 4: case 5: {
                const std::int32_t bl = r.i32("an array property length");
                const int elem = p.type == 4 ? 8 : 4;
                if (bl < 0 || bl % elem != 0)
                    r.fail("array property " + name + " of " + std::to_string(bl) + " bytes is not whole elements");
                if (std::size_t(bl) > r.remaining()) r.take(std::size_t(bl), "an array property");
                for (std::int32_t k = 0; k < bl / elem; ++k)
                    p.numbers.push_back(p.type == 4 ? r.f64("an array property") : double(r.i32("an array property")));
                break;
            }
            default: r.fail("property " + name + " has unknown type " + std::to_string(p.type));
        }
        if (!f.properties.emplace(name, std::move(p)).second) r.fail("property " + excerpt(name) + " appears twice");
    }
    if (r.remaining() != 0) r.fail(std::to_string(r.remaining()) + " bytes after the last property");
}

}  // namespace

XimFrame read_xim(const std::string& path, bool header_only, std::size_t memory_cap_bytes) {
    // A scan's frames are listed by their properties, which follow the pixels: for the header
    // alone, read the size fields and then only the part from the histogram on.
    const std::vector<std::uint8_t> bytes =
        header_only ? read_file_range(path, 0, 36) : read_file_bytes(path, memory_cap_bytes);
    ByteReader r(bytes, path);
    const std::string magic = r.chars(8, "the file type");
    if (magic != "VMS.XI") r.fail("not a Varian XIM file (file type '" + excerpt(magic) + "', expected 'VMS.XI')");
    r.i32("version");
    const std::int32_t w = r.i32("width"), h = r.i32("height");
    const std::int32_t bits = r.i32("bits per pixel"), bpp = r.i32("bytes per pixel");
    const std::int32_t compression = r.i32("compression indicator");
    XimFrame f;
    if (w < 0 || h < 0 || w > 16384 || h > 16384 || (w == 0) != (h == 0))
        r.fail("image size " + std::to_string(w) + "x" + std::to_string(h) + " is absurd");
    if (bpp != 1 && bpp != 2 && bpp != 4) r.fail("bytes per pixel " + std::to_string(bpp) + " (expected 1, 2 or 4)");
    if (bits != 8 * bpp) r.fail("bits per pixel " + std::to_string(bits) + " does not match " + std::to_string(bpp) + " bytes per pixel");
    if (compression != 0 && compression != 1) r.fail("compression indicator " + std::to_string(compression) + " (expected 0 or 1)");
    f.cols = w;
    f.rows = h;
    f.bytes_per_pixel = bpp;
    f.compressed = compression == 1;
    const std::size_t n = std::size_t(w) * std::size_t(h);
    if (n * 4 > memory_cap_bytes) r.fail("image of " + std::to_string(w) + "x" + std::to_string(h) + " is over the memory cap");
    const bool decode = !header_only && n > 0;
    if (header_only) {
        auto le32 = [&](std::size_t at, const char* what) {
            const std::vector<std::uint8_t> b4 = read_file_range(path, at, 4);
            ByteReader q(b4, path, at);
            return q.i32(what);
        };
        std::error_code ec;
        const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
        std::size_t hist = 0;
        std::int64_t buffer = 0;
        if (f.compressed) {
            const std::int64_t table = le32(32, "code table size");
            if (table < 0) r.fail("negative code table size");
            const std::int64_t stream = le32(std::size_t(36 + table), "compressed buffer size");
            if (stream < 0) r.fail("negative compressed buffer size");
            buffer = le32(std::size_t(40 + table + stream), "uncompressed buffer size");
            hist = std::size_t(44 + table + stream);
        } else {
            buffer = le32(32, "pixel buffer size");
            hist = std::size_t(36 + std::max<std::int64_t>(0, buffer));
        }
        if (n > 0 && buffer != std::int64_t(n) * bpp)
            r.fail("pixel buffer size " + std::to_string(buffer) + " does not match " + std::to_string(w) + "x" +
                   std::to_string(h) + "x" + std::to_string(bpp) + " bytes");
        if (ec || hist > file_size) r.fail("truncated: the pixel data run past the end of the file");
        const std::vector<std::uint8_t> tail = read_file_range(path, hist, std::size_t(file_size) - hist);
        ByteReader t(tail, path, hist);
        read_properties(t, f);
        return f;
    }

    if (f.compressed) {
        const std::int32_t table = r.i32("code table size");
        if (table < 0) r.fail("negative code table size");
        const std::uint8_t* codes = r.take(std::size_t(table), "the difference code table");
        const std::int32_t stream = r.i32("compressed buffer size");
        if (stream < 0) r.fail("negative compressed buffer size");
        const std::uint8_t* data = r.take(std::size_t(stream), "the compressed pixel buffer");
        if (decode) {
            check_varian_stream_sizes(std::size_t(table), std::size_t(stream), w, h, path);
            f.pixels.resize(n);
            const std::size_t used = decode_varian_predictive(codes, std::size_t(table), data, std::size_t(stream), w, h,
                                                              f.pixels.data(), path);
            if (used + 12 < std::size_t(stream))
                r.fail("compressed buffer of " + std::to_string(stream) + " bytes holds " + std::to_string(stream - used) +
                       " bytes beyond its pixels");
        }
        const std::int32_t unc = r.i32("uncompressed buffer size");
        if (n > 0 && std::size_t(unc) != n * std::size_t(bpp))
            r.fail("uncompressed buffer size " + std::to_string(unc) + " does not match " + std::to_string(w) + "x" +
                   std::to_string(h) + "x" + std::to_string(bpp) + " bytes");
    } else {
        const std::int32_t size = r.i32("pixel buffer size");
        if (size < 0 || std::size_t(size) != n * std::size_t(bpp))
            r.fail("pixel buffer size " + std::to_string(size) + " does not match " + std::to_string(w) + "x" +
                   std::to_string(h) + "x" + std::to_string(bpp) + " bytes");
        const std::uint8_t* p = r.take(std::size_t(size), "the pixel buffer");
        if (decode) f.pixels.resize(n);
        if (decode)
            for (std::size_t k = 0; k < n; ++k) {
                const std::uint8_t* q = p + k * std::size_t(bpp);
                f.pixels[k] = bpp == 1   ? q[0]
                              : bpp == 2 ? std::uint32_t(q[0] | (q[1] << 8))
                                         : std::uint32_t(q[0]) | (std::uint32_t(q[1]) << 8) |
                                               (std::uint32_t(q[2]) << 16) | (std::uint32_t(q[3]) << 24);
            }
    }

    read_properties(r, f);
    return f;
}

}  // namespace lt
