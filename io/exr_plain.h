// Plain OpenEXR files read without OpenEXR: one FLOAT channel, no compression, one scanline per
// chunk in increasing order, the data window at 0,0 equal to the display window. That is what
// lungtrack writes and what a projection series usually is; OpenEXR 3.1 copies such a file's
// pixels byte by byte, half the frame loader's time (issue #15). Anything else, or a plain file
// whose line offsets or chunk headers are not exactly where they must be, is left to OpenEXR.
#pragma once
#include <optional>
#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "io/exr_header.h"

namespace lt {

// The image when `layout` (from check_exr_header on the same file) is plain and every chunk is
// in place; nullopt otherwise (the caller reads it with OpenImageIO). `head`: the first bytes of
// the file as check_exr_header read them; only the rest is read here.
std::optional<ImageF> read_plain_exr(const std::string& path, const ExrLayout& layout, std::vector<std::uint8_t> head);

}  // namespace lt
