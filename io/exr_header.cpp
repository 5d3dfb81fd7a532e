#include "io/exr_header.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>
#include <vector>

#include "core/errors.h"
#include "core/printable.h"
#include "io/byte_reader.h"

namespace lt {
namespace {

// Bytes OpenEXR 3.1 reads for a typed attribute whose value has a fixed size. It reads that many
// whatever the attribute declares, so a declared size that differs desynchronises our walk from
// OpenEXR's: the 2nd fuzz finding was an opaque attribute hidden that way, whose 1.6 GB OpenEXR
// then allocated. Such a file is malformed anyway; it is refused.
const std::map<std::string, std::int64_t>& fixed_value_bytes() {
    static const std::map<std::string, std::int64_t> sizes = {
        {"box2i", 16},  {"box2f", 16},   {"chromaticities", 32}, {"compression", 1}, {"double", 8},
        {"envmap", 1},  {"float", 4},    {"int", 4},             {"keycode", 28},    {"lineOrder", 1},
        {"m33f", 36},   {"m33d", 72},    {"m44f", 64},           {"m44d", 128},      {"rational", 8},
        {"tiledesc", 9}, {"timecode", 8}, {"v2i", 8},            {"v2f", 8},         {"v2d", 16},
        {"v3i", 12},    {"v3f", 12},     {"v3d", 24},            {"deepImageState", 1},
    };
    return sizes;
}

std::uint32_t le32(const std::vector<std::uint8_t>& b, std::size_t at) {
    return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
           std::uint32_t(b[at + 3]) << 24;
}

class ExrHeaderWalk {
public:
    ExrHeaderWalk(const std::string& path, std::uintmax_t file_bytes, std::vector<std::uint8_t> bytes)
        : path_(path), file_bytes_(file_bytes), b_(std::move(bytes)) {}

    void run(std::size_t memory_cap_bytes) {
        cap_ = memory_cap_bytes;
        if (b_.size() < 8 || b_[0] != 0x76 || b_[1] != 0x2f || b_[2] != 0x31 || b_[3] != 0x01)
            throw InputError(path_, "cannot read image: not an OpenEXR file (no magic number)");
        const bool multipart = (b_[5] & 0x10) != 0;  // version field bit 12
        pos_ = 8;
        for (;;) {  // headers (several only for multi-part files), each a list of attributes
            if (!header()) return;
            if (!multipart || pos_ >= b_.size() || b_[pos_] == 0) break;
        }
        // Version 2, no flag but none (bit 9 tiled, 10 long names, 11 deep, 12 multi-part).
        const bool simple_file = b_[4] == 2 && (b_[5] & 0x1e) == 0 && b_[6] == 0 && b_[7] == 0;
        const Layout& l = layout_;
        const bool window_at_origin = l.data_window.size() == 16 && le32(l.data_window, 0) == 0 && le32(l.data_window, 4) == 0;
        if (simple_file && l.channels == 1 && l.float_channels == 1 && l.compression == 0 && l.line_order == 0 &&
            window_at_origin && l.data_window == l.display_window && l.width > 0 && l.height > 0 && l.width < (1 << 30) &&
            l.height < (1 << 30)) {
            result_.plain = true;
            result_.width = int(l.width);
            result_.height = int(l.height);
            result_.header_bytes = pos_;
        }
        result_.file_bytes = file_bytes_;
    }

    const ExrLayout& result() const { return result_; }
    std::vector<std::uint8_t> take_bytes() { return std::move(b_); }

private:
    // One header's attributes; false when the walk reaches the end of what is held (a header
    // over 1 MiB: the rest is OpenEXR's to check).
    bool header() {
        layout_ = Layout{};
        for (;;) {
            if (pos_ >= b_.size()) return false;
            if (b_[pos_] == 0) {  // an empty name ends the header
                ++pos_;
                check_layout();
                return true;
            }
            std::string name, type;
            if (!text("name", name) || !text("type", type) || pos_ + 4 > b_.size()) return false;
            const std::int32_t size = std::int32_t(le32(b_, pos_));
            pos_ += 4;
            if (size < 0 || std::uintmax_t(size) > file_bytes_ - pos_)
                refuse(name, type, "declares " + std::to_string(size) + " bytes; the file has " +
                                       std::to_string(file_bytes_ - pos_) + " left");
            if (!value(name, type, std::size_t(size))) return false;
            pos_ += std::size_t(size);
        }
    }

    // The checks of the value OpenEXR reads by its type rather than by its declared size.
    bool value(const std::string& name, const std::string& type, std::size_t size) {
        const auto fixed = fixed_value_bytes().find(type);
        if (fixed != fixed_value_bytes().end() && std::int64_t(size) != fixed->second)
            refuse(name, type, "declares " + std::to_string(size) + " bytes; its type has " + std::to_string(fixed->second));
        if (type == "preview") {  // width, height, then 4 bytes a pixel, allocated from the two
            if (size < 8) refuse(name, type, "is shorter than its width and height");
            if (pos_ + 8 > b_.size()) return false;
            const std::uint64_t w = le32(b_, pos_), h = le32(b_, pos_ + 4);
            if (8 + 4 * w * h != size)
                refuse(name, type, "declares " + std::to_string(size) + " bytes for a " + std::to_string(w) + "x" +
                                       std::to_string(h) + " preview");
        }
        if (type == "chlist") return channel_list(name, size);
        if (pos_ + size > b_.size()) return true;  // past what is held: OpenEXR's to check
        if (name == "dataWindow" && type == "box2i") {
            layout_.width = std::int64_t(std::int32_t(le32(b_, pos_ + 8))) - std::int32_t(le32(b_, pos_)) + 1;
            layout_.height = std::int64_t(std::int32_t(le32(b_, pos_ + 12))) - std::int32_t(le32(b_, pos_ + 4)) + 1;
            layout_.data_window.assign(b_.begin() + std::ptrdiff_t(pos_), b_.begin() + std::ptrdiff_t(pos_ + 16));
        }
        if (name == "displayWindow" && type == "box2i")
            layout_.display_window.assign(b_.begin() + std::ptrdiff_t(pos_), b_.begin() + std::ptrdiff_t(pos_ + 16));
        if (name == "lineOrder" && type == "lineOrder") layout_.line_order = b_[pos_];
        if (name == "compression" && type == "compression") layout_.compression = b_[pos_];
        if (name == "tiles" && type == "tiledesc") {
            layout_.tile_width = le32(b_, pos_);
            layout_.tile_height = le32(b_, pos_ + 4);
        }
        return true;
    }

    // OpenEXR sizes its decoding buffers from the header before it reads a pixel: a line offset
    // per chunk, and per chunk of rows (1 to 256 by compression, DWAB's 256 for one it does not
    // know) a few buffers of the rows' bytes, or a tile's. A header within the file's size can
    // still declare a window of 2^31 pixels a row (3rd fuzz finding: 1.4 GB at open); those
    // sizes must fit in the memory cap, with room for OpenEXR's several buffers (x8).
    void check_layout() const {
        if (layout_.width <= 0 || layout_.height <= 0) return;  // no data window: OpenEXR refuses it
        const std::uint64_t w = std::uint64_t(layout_.width), h = std::uint64_t(layout_.height);
        const std::uint64_t pixel_bytes = std::max<std::uint64_t>(layout_.pixel_bytes, 1);
        const std::uint64_t cap = cap_;
        if (w > cap / h || w * h > cap / pixel_bytes)
            refuse_layout("a data window of " + std::to_string(w) + "x" + std::to_string(h) + " pixels");
        static const int kRowsPerChunk[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
        const std::uint64_t rows = layout_.compression < 10 ? std::uint64_t(kRowsPerChunk[layout_.compression]) : 256;
        if (w * pixel_bytes > cap / 8 / rows)
            refuse_layout("rows of " + std::to_string(w * pixel_bytes) + " bytes decoded " + std::to_string(rows) + " at a time");
        const std::uint64_t tw = layout_.tile_width, th = layout_.tile_height;
        if (tw > 0 && th > 0 && (tw > cap / th || tw * th > cap / 8 / pixel_bytes))
            refuse_layout("tiles of " + std::to_string(tw) + "x" + std::to_string(th) + " pixels");
    }

    [[noreturn]] void refuse_layout(const std::string& what) const {
        throw InputError(path_, "cannot read image: the EXR header declares " + what + ": over the memory cap");
    }

    // OpenEXR reads a channel list entry by entry up to an empty name, not by the declared size:
    // the entries must end exactly where the attribute does.
    bool channel_list(const std::string& name, std::size_t size) {
        const std::size_t end = pos_ + size;
        std::size_t at = pos_;
        for (;;) {
            if (at >= b_.size()) return false;
            if (at >= end) refuse(name, "chlist", "runs past its declared " + std::to_string(size) + " bytes");
            if (b_[at] == 0) break;
            while (at < b_.size() && b_[at] != 0) ++at;
            if (at + 5 <= b_.size()) layout_.pixel_bytes += b_[at + 1] == 1 ? 2 : 4;  // HALF, else UINT/FLOAT
            ++layout_.channels;
            // FLOAT (2), sampled at every pixel (x and y sampling 1).
            if (at + 17 <= b_.size() && le32(b_, at + 1) == 2 && le32(b_, at + 9) == 1 && le32(b_, at + 13) == 1)
                ++layout_.float_channels;
            at += 1 + 16;  // the name's NUL, then pixel type, linear flag, reserved, x and y sampling
        }
        if (at + 1 != end) refuse(name, "chlist", "ends " + std::to_string(end - at - 1) + " bytes before its declared end");
        return true;
    }

    // A NUL-terminated name into `out`; false when the bytes held end first (a header over 1 MiB).
    bool text(const char* what, std::string& out) {
        std::size_t end = pos_;
        while (end < b_.size() && b_[end] != 0) ++end;
        if (end >= b_.size()) {
            if (b_.size() == file_bytes_)
                throw InputError(path_, std::string("cannot read image: the EXR header ends inside an attribute ") + what);
            return false;
        }
        out.assign(reinterpret_cast<const char*>(b_.data() + pos_), end - pos_);
        pos_ = end + 1;
        return true;
    }

    [[noreturn]] void refuse(const std::string& name, const std::string& type, const std::string& what) const {
        throw InputError(path_, "cannot read image: EXR attribute '" + excerpt(name) + "' (" + excerpt(type) + ") " + what);
    }

    // What one header says of its pixels' layout (OpenEXR's defaults where it says nothing).
    struct Layout {
        std::int64_t width = 0, height = 0;
        std::uint64_t pixel_bytes = 0;
        unsigned compression = 0;
        std::uint32_t tile_width = 0, tile_height = 0;
        int channels = 0, float_channels = 0;  // for ExrLayout::plain
        unsigned line_order = 0;
        std::vector<std::uint8_t> data_window, display_window;  // their 16 bytes, as stored
    };
    ExrLayout result_;

    const std::string& path_;
    std::size_t cap_ = 0;
    Layout layout_;
    std::uintmax_t file_bytes_;
    std::vector<std::uint8_t> b_;
    std::size_t pos_ = 0;
};

}  // namespace

ExrLayout check_exr_header(const std::string& path, std::size_t memory_cap_bytes, std::vector<std::uint8_t>* head) {
    std::error_code ec;
    const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read its size: " + ec.message());
    ExrHeaderWalk walk(path, file_bytes, read_file_range(path, 0, std::size_t(std::min<std::uintmax_t>(file_bytes, 1 << 20))));
    walk.run(memory_cap_bytes);
    if (head) *head = walk.take_bytes();
    return walk.result();
}

}  // namespace lt
