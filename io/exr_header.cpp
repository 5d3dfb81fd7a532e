#include "io/exr_header.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/errors.h"
#include "core/printable.h"
#include "io/byte_reader.h"

namespace lt {

void check_exr_header(const std::string& path) {
    std::error_code ec;
    const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read its size: " + ec.message());
    const std::vector<std::uint8_t> b = read_file_range(path, 0, std::size_t(std::min<std::uintmax_t>(file_bytes, 1 << 20)));
    if (b.size() < 8 || b[0] != 0x76 || b[1] != 0x2f || b[2] != 0x31 || b[3] != 0x01)
        throw InputError(path, "cannot read image: not an OpenEXR file (no magic number)");
    const bool multipart = (b[5] & 0x10) != 0;  // version field bit 12
    std::size_t pos = 8;
    // A NUL-terminated name into `out`; false when the bytes held end first (a header over 1 MiB).
    auto text = [&](const char* what, std::string& out) {
        std::size_t end = pos;
        while (end < b.size() && b[end] != 0) ++end;
        if (end >= b.size()) {
            if (b.size() == file_bytes) throw InputError(path, std::string("cannot read image: the EXR header ends inside an attribute ") + what);
            return false;
        }
        out.assign(reinterpret_cast<const char*>(b.data() + pos), end - pos);
        pos = end + 1;
        return true;
    };
    for (;;) {  // headers (several only for multi-part files), each a list of attributes
        for (;;) {
            if (pos >= b.size()) return;  // past what is held: the rest is OpenEXR's to check
            if (b[pos] == 0) {            // an empty name ends the header
                ++pos;
                break;
            }
            std::string name, type;
            if (!text("name", name) || !text("type", type) || pos + 4 > b.size()) return;
            const std::int32_t size = std::int32_t(std::uint32_t(b[pos]) | std::uint32_t(b[pos + 1]) << 8 |
                                                   std::uint32_t(b[pos + 2]) << 16 | std::uint32_t(b[pos + 3]) << 24);
            pos += 4;
            if (size < 0 || std::uintmax_t(size) > file_bytes - pos)
                throw InputError(path, "cannot read image: EXR attribute '" + excerpt(name) + "' (" + excerpt(type) + ") declares " +
                                           std::to_string(size) + " bytes; the file has " +
                                           std::to_string(file_bytes - pos) + " left");
            pos += std::size_t(size);
        }
        if (!multipart || pos >= b.size() || b[pos] == 0) return;
    }
}

}  // namespace lt
