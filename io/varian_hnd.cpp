#include "io/varian_hnd.h"

#include <cmath>

#include "io/byte_reader.h"

namespace lt {

std::size_t decode_varian_predictive(const std::uint8_t* codes, std::size_t code_bytes, const std::uint8_t* stream,
                                     std::size_t stream_bytes, int cols, int rows, std::uint32_t* out,
                                     const std::string& path) {
    const std::size_t w = std::size_t(cols), n = std::size_t(cols) * std::size_t(rows);
    const std::size_t seed = std::min(n, w + 1);
    if (stream_bytes < seed * 4)
        throw InputError(path, "compressed pixel stream of " + std::to_string(stream_bytes) +
                                   " bytes runs past its end in the first row (needs " + std::to_string(seed * 4) + ")");
    for (std::size_t k = 0; k < seed; ++k) {
        const std::uint8_t* p = stream + 4 * k;
        out[k] = std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
    }
    const std::size_t coded = n - seed;
    if (code_bytes * 4 < coded)
        throw InputError(path, "code table of " + std::to_string(code_bytes) + " bytes covers fewer than the " +
                                   std::to_string(coded) + " coded pixels");
    std::size_t j = seed * 4;
    for (std::size_t k = seed; k < n; ++k) {
        const std::size_t c = k - seed;
        const unsigned code = (codes[c / 4] >> (2 * (c % 4))) & 3u;
        const std::size_t nb = code == 0 ? 1 : code == 1 ? 2 : 4;
        if (code == 3) throw InputError(path, "invalid difference code 3 at pixel " + std::to_string(k));
        if (j + nb > stream_bytes)
            throw InputError(path, "compressed pixel stream runs past its end at pixel " + std::to_string(k) + " of " +
                                       std::to_string(n) + " (" + std::to_string(stream_bytes) + " bytes)");
        const std::uint8_t* p = stream + j;
        std::uint32_t diff;
        if (nb == 1) diff = std::uint32_t(std::int32_t(std::int8_t(p[0])));
        else if (nb == 2) diff = std::uint32_t(std::int32_t(std::int16_t(std::uint16_t(p[0] | (p[1] << 8)))));
        else diff = std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
        j += nb;
        out[k] = diff + out[k - 1] + out[k - w] - out[k - w - 1];
    }
    return j;
}

void check_varian_stream_sizes(std::size_t code_bytes, std::size_t stream_bytes, int cols, int rows,
                               const std::string& path) {
    const std::size_t n = std::size_t(cols) * std::size_t(rows), seed = std::min(n, std::size_t(cols) + 1);
    const std::size_t coded = n - seed;
    if (code_bytes * 4 < coded)
        throw InputError(path, "code table of " + std::to_string(code_bytes) + " bytes covers fewer than the " +
                                   std::to_string(coded) + " coded pixels");
    if (stream_bytes < seed * 4 + coded)
        throw InputError(path, "compressed pixel stream of " + std::to_string(stream_bytes) + " bytes runs past its end: " +
                                   std::to_string(cols) + "x" + std::to_string(rows) + " pixels need at least " +
                                   std::to_string(seed * 4 + coded));
}

HndFrame read_hnd(const std::string& path, bool header_only, std::size_t memory_cap_bytes) {
    // The header alone when that is all we need (a scan's frames are listed by their headers).
    const std::vector<std::uint8_t> bytes =
        header_only ? read_file_range(path, 0, kHndHeaderBytes) : read_file_bytes(path, memory_cap_bytes);
    ByteReader r(bytes, path);
    if (bytes.size() < kHndHeaderBytes)
        r.fail("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the 1024-byte HND header");
    HndFrame f;
    r.seek(120, "header");
    const std::uint32_t sx = r.u32("SizeX"), sy = r.u32("SizeY");
    if (sx < 2 || sy < 2 || sx > 16384 || sy > 16384)
        r.fail("image size " + std::to_string(sx) + "x" + std::to_string(sy) + " is absurd (expected 2..16384 each)");
    f.cols = int(sx);
    f.rows = int(sy);
    auto at = [&](std::size_t off, const char* what) {
        r.seek(off, what);
        return r.f64(what);
    };
    f.gantry_rtn_deg = at(168, "dGantryRtn");
    f.sad_mm = at(176, "dSAD");
    f.sfd_mm = at(184, "dSFD");
    f.idu_pos_lng_cm = at(280, "dIDUPosLng");
    f.idu_pos_lat_cm = at(288, "dIDUPosLat");
    f.idu_pos_vrt_cm = at(296, "dIDUPosVrt");
    f.couch_vrt_cm = at(328, "dCouchVrt");
    f.couch_lng_cm = at(336, "dCouchLng");
    f.couch_lat_cm = at(344, "dCouchLat");
    f.pixel_x_mm = at(352, "dIDUResolutionX");
    f.pixel_y_mm = at(360, "dIDUResolutionY");
    f.ct_projection_angle_deg = at(432, "dCTProjectionAngle");
    f.norm_chamber = at(440, "dCTNormChamber");
    if (!(f.pixel_x_mm > 0.0 && f.pixel_x_mm < 100.0 && f.pixel_y_mm > 0.0 && f.pixel_y_mm < 100.0))
        r.fail("pixel size (dIDUResolutionX/Y) " + std::to_string(f.pixel_x_mm) + " x " + std::to_string(f.pixel_y_mm) +
               " mm is not a positive finite size");
    for (double v : {f.gantry_rtn_deg, f.ct_projection_angle_deg, f.idu_pos_lat_cm, f.idu_pos_lng_cm, f.idu_pos_vrt_cm,
                     f.couch_vrt_cm, f.couch_lng_cm, f.couch_lat_cm, f.norm_chamber})
        if (!std::isfinite(v)) r.fail("a header angle or position is not finite");
    if (header_only) return f;

    const std::size_t n = std::size_t(sx) * sy;
    if (n * 4 > memory_cap_bytes) r.fail("image of " + std::to_string(sx) + "x" + std::to_string(sy) + " is over the memory cap");
    const std::size_t code_bytes = (std::size_t(sy) - 1) * sx / 4;
    r.seek(kHndHeaderBytes, "pixel data");
    const std::uint8_t* codes = r.take(code_bytes, "the difference code table");
    check_varian_stream_sizes(code_bytes, r.remaining(), f.cols, f.rows, path);
    f.pixels.resize(n);
    const std::size_t used = decode_varian_predictive(codes, code_bytes, bytes.data() + r.pos(), r.remaining(), f.cols,
                                                      f.rows, f.pixels.data(), path);
    // The writer may pad the last code byte's unused differences (up to 3 pixels of 4 bytes).
    if (r.remaining() > used + 12)
        r.fail(std::to_string(r.remaining() - used) + " bytes follow the pixel stream: the file does not match its header");
    return f;
}

}  // namespace lt
