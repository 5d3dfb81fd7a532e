// Test-side writers of the vendor formats, built from their published layouts (RTK's and
// TIGRE's readers, docs/formats.md), not through any code of ours: a little-endian byte
// builder, the HIS / HND / XIM files, and the scan folders' XML.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/errors.h"

namespace lt::test {

// The message of the InputError `f` throws ("" when it throws none).
template <class F>
std::string input_error(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// Saves `b` as `path`, reads it with `read(path)` and expects an InputError naming the file and
// containing `what`.
template <class B, class Read>
void expect_refused(const B& b, const std::string& path, Read&& read, const std::string& what) {
    b.save(path);
    const std::string msg = input_error([&] { read(path); });
    EXPECT_NE(msg.find(path + ": "), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << what << " / " << msg;
}

struct Bytes {
    std::vector<std::uint8_t> b;
    Bytes& u8(unsigned v) { b.push_back(std::uint8_t(v)); return *this; }
    Bytes& u16(unsigned v) { u8(v & 0xFF); return u8((v >> 8) & 0xFF); }
    Bytes& u32(std::uint32_t v) { for (int k = 0; k < 4; ++k) u8((v >> (8 * k)) & 0xFF); return *this; }
    Bytes& i32(std::int32_t v) { return u32(std::uint32_t(v)); }
    Bytes& i16(int v) { return u16(std::uint16_t(std::int16_t(v))); }
    Bytes& i8(int v) { return u8(std::uint8_t(std::int8_t(v))); }
    Bytes& f64(double v) { std::uint64_t x; std::memcpy(&x, &v, 8); for (int k = 0; k < 8; ++k) u8((x >> (8 * k)) & 0xFF); return *this; }
    Bytes& text(const std::string& s, std::size_t n) { for (std::size_t k = 0; k < n; ++k) u8(k < s.size() ? std::uint8_t(s[k]) : 0); return *this; }
    Bytes& raw(const std::string& s) { for (char c : s) u8(std::uint8_t(c)); return *this; }
    Bytes& zeros(std::size_t n) { b.insert(b.end(), n, 0); return *this; }
    Bytes& append(const Bytes& o) { b.insert(b.end(), o.b.begin(), o.b.end()); return *this; }
    void put_f64(std::size_t at, double v) { std::uint64_t x; std::memcpy(&x, &v, 8); for (int k = 0; k < 8; ++k) b[at + k] = std::uint8_t((x >> (8 * k)) & 0xFF); }
    void put_u32(std::size_t at, std::uint32_t v) { for (int k = 0; k < 4; ++k) b[at + k] = std::uint8_t((v >> (8 * k)) & 0xFF); }
    void save(const std::string& path) const {
        std::ofstream f(path, std::ios::binary);
        f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    }
};

inline void save_text(const std::string& path, const std::string& s) { std::ofstream(path, std::ios::binary) << s; }

// HIS: 68-byte header (type 0x7000, header size 68, version 100, file size, image header size,
// ULX ULY BRX BRY, frames, correction, integration time, type of numbers 4), extra header, u16
// pixels. cols = BRY−ULY+1 (the fast axis), rows = BRX−ULX+1.
inline Bytes his_file(int cols, int rows, const std::vector<std::vector<std::uint16_t>>& frames, int extra = 32) {
    Bytes h;
    const std::uint32_t size = std::uint32_t(68 + extra + frames.size() * std::size_t(cols * rows) * 2);
    h.u16(0x7000).u16(68).u16(100).u32(size).u16(std::uint16_t(extra));
    h.u16(0).u16(0).u16(std::uint16_t(rows - 1)).u16(std::uint16_t(cols - 1));
    h.u16(std::uint16_t(frames.size())).u16(0).f64(0.1).u16(4);
    h.zeros(68 - h.b.size()).zeros(std::size_t(extra));
    for (const auto& f : frames)
        for (std::uint16_t v : f) h.u16(v);
    return h;
}

// Varian's predictive code: first cols+1 pixels as u32, then per pixel the difference from
// left + up − up-left as int8/int16/int32 with 2-bit codes, 4 per byte, low bits first.
struct VarianCode {
    Bytes table, stream;
};
inline VarianCode varian_encode(const std::vector<std::uint32_t>& px, int cols, std::size_t table_bytes) {
    VarianCode c;
    const std::size_t w = std::size_t(cols), seed = w + 1;
    for (std::size_t k = 0; k < seed; ++k) c.stream.u32(px[k]);
    c.table.zeros(table_bytes);
    for (std::size_t k = seed; k < px.size(); ++k) {
        const std::int64_t d = std::int64_t(std::int32_t(px[k] - px[k - 1] - px[k - w] + px[k - w - 1]));
        const unsigned code = (d >= -128 && d < 128) ? 0 : (d >= -32768 && d < 32768) ? 1 : 2;
        c.table.b[(k - seed) / 4] |= std::uint8_t(code << (2 * ((k - seed) % 4)));
        if (code == 0) c.stream.i8(int(d));
        else if (code == 1) c.stream.i16(int(d));
        else c.stream.i32(std::int32_t(d));
    }
    return c;
}

struct HndHeader {
    double gantry_deg = 0.0, kv_angle_deg = 0.0, pixel_mm = 0.388, norm_chamber = 0.0;
    double idu_lat_cm = 0.0, couch_lat_cm = 0.0, couch_lng_cm = 0.0, couch_vrt_cm = 0.0;
};
// HND: 1024-byte header (sizes at 120/124, doubles at their offsets), code table of
// (rows−1)·cols/4 bytes, the stream.
inline Bytes hnd_file(int cols, int rows, const std::vector<std::uint32_t>& px, const HndHeader& hh) {
    Bytes h;
    h.text("VARIAN hnd test", 32).zeros(1024 - 32);
    h.put_u32(120, std::uint32_t(cols));
    h.put_u32(124, std::uint32_t(rows));
    h.put_f64(168, hh.gantry_deg);
    h.put_f64(176, 1000.0);
    h.put_f64(184, 1500.0);
    h.put_f64(288, hh.idu_lat_cm);
    h.put_f64(328, hh.couch_vrt_cm);
    h.put_f64(336, hh.couch_lng_cm);
    h.put_f64(344, hh.couch_lat_cm);
    h.put_f64(352, hh.pixel_mm);
    h.put_f64(360, hh.pixel_mm);
    h.put_f64(432, hh.kv_angle_deg);
    h.put_f64(440, hh.norm_chamber);
    const VarianCode c = varian_encode(px, cols, std::size_t(rows - 1) * std::size_t(cols) / 4);
    h.append(c.table).append(c.stream);
    return h;
}

// XIM property values: a double (type 1), an int (type 0) or a string (type 2).
struct XimProp {
    int type = 1;
    double d = 0.0;
    std::string s;
};
inline XimProp xim_double(double v) { return XimProp{1, v, {}}; }

inline Bytes xim_file(int cols, int rows, const std::vector<std::uint32_t>& px, bool compressed,
                      const std::map<std::string, XimProp>& props, int bpp = 4) {
    Bytes x;
    x.text("VMS.XI", 8).i32(1).i32(cols).i32(rows).i32(8 * bpp).i32(bpp).i32(compressed ? 1 : 0);
    if (compressed) {
        const std::size_t coded = px.size() - std::size_t(cols) - 1;
        const VarianCode c = varian_encode(px, cols, (coded + 3) / 4);
        x.i32(std::int32_t(c.table.b.size())).append(c.table).i32(std::int32_t(c.stream.b.size())).append(c.stream);
        x.i32(std::int32_t(px.size() * std::size_t(bpp)));
    } else {
        x.i32(std::int32_t(px.size() * std::size_t(bpp)));
        for (std::uint32_t v : px) {
            if (bpp == 1) x.u8(v);
            else if (bpp == 2) x.u16(v);
            else x.u32(v);
        }
    }
    x.i32(2).i32(7).i32(9);  // a two-bin histogram
    x.i32(std::int32_t(props.size()));
    for (const auto& [name, p] : props) {
        x.i32(std::int32_t(name.size())).raw(name).i32(p.type);
        if (p.type == 0) x.i32(std::int32_t(p.d));
        else if (p.type == 1) x.f64(p.d);
        else x.i32(std::int32_t(p.s.size())).raw(p.s);
    }
    return x;
}

}  // namespace lt::test
