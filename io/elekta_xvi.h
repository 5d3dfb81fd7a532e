// Elekta XVI projections: the `.his` frames of a scan (Heimann HIS) and the scan's
// `_Frames.xml` (layout learnt from RTK's rtkHisImageIO and rtkElektaXVI5GeometryXMLFileReader).
//
// .his, little-endian: a 68-byte header — u16 file type 0x7000, u16 header size 68, u16 header
// version, u32 file size, u16 image header size (the extra header after these 68 bytes),
// u16 ULX, ULY, BRX, BRY, u16 number of frames, u16 correction, f64 integration time,
// u16 type of numbers (4: 16-bit unsigned), reserved to byte 68 — then the extra header, then
// the frames, each (BRY−ULY+1)·(BRX−ULX+1) u16 pixels (RTK's reading: the first count is the
// fast-varying one, the columns).
//
// _Frames.xml: <ProjectionImages><Frames><Frame> with <Seq>, <DeltaMS>, <GantryAngle>,
// <Exposed>, <Inactive>, <UCentre>, <VCentre> (the flex map's panel centre, mm) per frame.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/geometry.h"

namespace lt {

struct HisFile {
    int cols = 0, rows = 0, frames = 0;
    std::size_t data_offset = 0;           // first pixel byte (68 + image header size)
    std::vector<std::uint16_t> pixels;     // the one frame asked for (cols*rows, as stored)
};

// Reads the header and, unless frame < 0, that frame's pixels. InputError: wrong file type,
// header size other than 68, absurd corners, a type of numbers other than 4, a file whose size
// does not match header + frames, a frame index out of range.
HisFile read_his(const std::string& path, int frame = 0, std::size_t memory_cap_bytes = kDefaultMemoryCapBytes);

// XVI's fixed geometry (RTK uses the same constants: XVI writes no per-scan SAD/SID in the
// scan folder) and its 409.6 mm panel.
inline constexpr double kXviSadMm = 1000.0;
inline constexpr double kXviSidMm = 1536.0;
inline constexpr double kXviPanelMm = 409.6;

// True when `dir` holds a `_Frames.xml`.
bool is_xvi_scan_folder(const std::string& dir);

// The scan in `dir`: its `.his` frames (sorted by name, one frame per <Frame> in order; or
// one multi-frame .his holding them all) and `_Frames.xml`. Frames not exposed or inactive are
// skipped. Angles as written (no wrapping); offset = (−UCentre, +VCentre) (RTK's
// ProjectionOffset = −centre, and its v axis is our −v̂); rows flipped (io/rtk_geometry.h).
// InputError for a missing file or tag (named), a frame count that does not match, frames of
// different sizes, no exposed frame.
CbctGeometry read_xvi_scan(const std::string& dir);

}  // namespace lt
