// A walk over an OpenEXR file's header before OpenImageIO opens it. OpenEXR 3.1 allocates each
// attribute's declared size before reading the value, so a 400-byte file declaring a 1.8 GB
// attribute made it allocate 1.8 GB (found by fuzz/projection_image.cpp). Every declared size
// must fit in what the file holds, and each typed value must be what OpenEXR will read (a fixed
// size for its type, a channel list that ends where it says, a preview of 4 bytes a pixel):
// otherwise our walk and OpenEXR's part ways and an attribute we never saw is allocated.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace lt {

// What the walk saw of a single-part scanline file's layout: enough to tell the plain files
// (one FLOAT channel, no compression, the data window at 0,0 equal to the display window, rows
// in increasing order) that io/exr_plain.h reads without OpenEXR. plain is false for anything else.
struct ExrLayout {
    bool plain = false;
    int width = 0, height = 0;
    std::size_t header_bytes = 0;  // magic, version and attributes: where the line offset table starts
    std::uint64_t file_bytes = 0;  // the file's size when it was walked
};

// InputError naming the file when the magic number is wrong, an attribute name or type runs past
// the header, or an attribute declares a negative size, more bytes than the file has left, or a
// size its type does not have; and when the data window, or the buffers OpenEXR decodes a chunk
// of rows or a tile into, would be over memory_cap_bytes.
// Headers longer than 1 MiB are checked up to there (real ones are a few hundred bytes).
// Returns the layout (ExrLayout::plain false for anything but the plain files); `head`, when
// given, receives the bytes the walk read (the file's first MiB), so a reader need not read them again.
ExrLayout check_exr_header(const std::string& path, std::size_t memory_cap_bytes, std::vector<std::uint8_t>* head = nullptr);

}  // namespace lt
