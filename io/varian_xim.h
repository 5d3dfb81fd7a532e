// Varian TrueBeam `.xim` projection frames (layout learnt from RTK's rtkXimImageIO and
// TIGRE's XIM reader). Little-endian:
//   char[8] "VMS.XI\0\0", i32 version, i32 width, i32 height, i32 bits per pixel,
//   i32 bytes per pixel, i32 compression (0 or 1);
//   compressed: i32 code table size, the table, i32 stream size, the predictive stream
//     (io/varian_hnd.h), i32 uncompressed size;
//   uncompressed: i32 buffer size, width·height pixels of `bytes per pixel` (1, 2 unsigned or 4);
//   i32 histogram bins, bins × i32; i32 property count, then per property:
//     i32 name length, name, i32 type, value: 0 int32, 1 double, 2 string (i32 length + bytes),
//     4 double array (i32 byte length + doubles), 5 int32 array (i32 byte length + int32s).
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.h"

namespace lt {

struct XimProperty {
    int type = 0;                // 0 int, 1 double, 2 string, 4 double array, 5 int array
    std::vector<double> numbers; // types 0, 1, 4, 5
    std::string text;            // type 2
};

struct XimFrame {
    int cols = 0, rows = 0;
    int bytes_per_pixel = 0;
    bool compressed = false;
    std::map<std::string, XimProperty> properties;
    std::vector<std::uint32_t> pixels;  // cols*rows, row-major as stored; empty for header_only
                                        // or a frame with no image (0x0, which XIM allows)

    // A scalar numeric property (types 0 and 1, or an array of one), if present.
    std::optional<double> number(const std::string& name) const;
};

// InputError: wrong magic, absurd sizes, a buffer size that does not match width·height·bytes,
// a compressed stream that runs past its end or past its stated size, truncated properties, an
// unknown property type. (Properties are returned as stored; users check the ones they use.)
XimFrame read_xim(const std::string& path, bool header_only = false,
                  std::size_t memory_cap_bytes = kDefaultMemoryCapBytes);

}  // namespace lt
