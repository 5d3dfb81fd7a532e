// Varian OBI `.hnd` projection frames, and Varian's lossless predictive pixel code shared by
// `.hnd` and TrueBeam `.xim` (layout learnt from RTK's rtkHndImageIO / rtkXimImageIO).
//
// .hnd: a 1024-byte little-endian header (sFileType[32], FileLength u32, ..., SizeX u32 at
// byte 120, SizeY u32 at 124, then doubles: dGantryRtn at 168, dSAD 176, dSFD 184, ...
// dIDUPosLng/Lat/Vrt at 280/288/296, dCouchVrt/Lng/Lat at 328/336/344, dIDUResolutionX/Y at
// 352/360, dCTProjectionAngle at 432, dCTNormChamber at 440), then the compressed pixels:
// a code table of (SizeY−1)·SizeX/4 bytes, then the predictive stream (below).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/errors.h"

namespace lt {

// Varian's predictive code. Pixels in row-major order p[0..n); the first cols+1 are stored
// as uint32 in `stream`; every later pixel k is predicted as p[k−1] + p[k−cols] − p[k−cols−1]
// (on the flat index: the row's first pixel uses the previous row's last) and the stream holds
// the difference as int8, int16 or int32 as the 2-bit code of that pixel says (0, 1, 2; 3 is
// invalid). Codes are packed four per byte, the first pixel in the low bits.
// Returns the stream bytes used. InputError (naming `path`) when the table or the stream is too
// short ("runs past its end") or a code is 3. Arithmetic is modulo 2^32, as the 32-bit pixels.
std::size_t decode_varian_predictive(const std::uint8_t* codes, std::size_t code_bytes, const std::uint8_t* stream,
                                     std::size_t stream_bytes, int cols, int rows, std::uint32_t* out,
                                     const std::string& path);

// Whether a code table and stream of these sizes can hold cols×rows pixels at all (each
// difference takes at least one byte): checked before the pixels are allocated, so an absurd
// header on a small file is refused without a huge allocation. InputError when not.
void check_varian_stream_sizes(std::size_t code_bytes, std::size_t stream_bytes, int cols, int rows,
                               const std::string& path);

struct HndFrame {
    int cols = 0, rows = 0;
    double gantry_rtn_deg = 0.0;
    double sad_mm = 0.0, sfd_mm = 0.0;          // as written (the header's units: mm on OBI)
    double idu_pos_lng_cm = 0.0, idu_pos_lat_cm = 0.0, idu_pos_vrt_cm = 0.0;
    double couch_vrt_cm = 0.0, couch_lng_cm = 0.0, couch_lat_cm = 0.0;
    double pixel_x_mm = 0.0, pixel_y_mm = 0.0;  // dIDUResolutionX/Y
    double ct_projection_angle_deg = 0.0;       // the kV source angle
    double norm_chamber = 0.0;
    std::vector<std::uint32_t> pixels;          // cols*rows, row-major as stored; empty for header_only
};

inline constexpr std::size_t kHndHeaderBytes = 1024;

// InputError for a short header, absurd sizes (0 or over 16384), non-finite or non-positive
// pixel sizes, non-finite angles, a stream that runs past the end of the file, or an image over
// memory_cap_bytes.
HndFrame read_hnd(const std::string& path, bool header_only = false,
                  std::size_t memory_cap_bytes = kDefaultMemoryCapBytes);

}  // namespace lt
