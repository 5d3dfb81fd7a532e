#include "app/ui/rgba_image.h"

#include <algorithm>
#include <array>
#include <cstring>

#include <zlib.h>

#include "app/ui/font.h"
#include "core/atomic_file.h"
#include "core/errors.h"

#include <fstream>

namespace lt::ui {

RgbaImage::RgbaImage(int w, int h, Color fill) : width(w), height(h) {
    if (w < 0 || h < 0) throw UsageError("RgbaImage: negative size");
    px.resize(std::size_t(w) * std::size_t(h) * 4);
    for (std::size_t i = 0; i < px.size(); i += 4) {
        px[i] = fill.r;
        px[i + 1] = fill.g;
        px[i + 2] = fill.b;
        px[i + 3] = fill.a;
    }
}

namespace {

inline void blend(std::uint8_t* p, Color c) {
    if (c.a == 255) {
        p[0] = c.r, p[1] = c.g, p[2] = c.b, p[3] = 255;
        return;
    }
    const int a = c.a, ia = 255 - a;
    p[0] = std::uint8_t((c.r * a + p[0] * ia + 127) / 255);
    p[1] = std::uint8_t((c.g * a + p[1] * ia + 127) / 255);
    p[2] = std::uint8_t((c.b * a + p[2] * ia + 127) / 255);
    p[3] = std::uint8_t(a + (p[3] * ia + 127) / 255);
}

void fill_rect_raw(std::uint8_t* rgba, int width, int height, std::size_t stride, Rect r, Color c) {
    const Rect clip = r.intersect(Rect{0, 0, width, height});
    for (int y = clip.y; y < clip.y + clip.h; ++y)
        for (int x = clip.x; x < clip.x + clip.w; ++x) blend(rgba + std::size_t(y) * stride + std::size_t(x) * 4, c);
}

}  // namespace

void draw_text_rgba8(std::uint8_t* rgba, int width, int height, std::size_t stride_bytes, int x, int y,
                     std::string_view text, Color color, int scale) {
    scale = std::max(1, scale);
    int pen_x = x, pen_y = y;
    for (char ch : text) {
        if (ch == '\n') {
            pen_x = x;
            pen_y += kGlyphH * scale;
            continue;
        }
        const auto& rows = glyph_rows(ch);
        for (int gy = 0; gy < kGlyphH; ++gy) {
            if (!rows[std::size_t(gy)]) continue;
            for (int gx = 0; gx < kGlyphW; ++gx)
                if ((rows[std::size_t(gy)] >> (7 - gx)) & 1u)
                    fill_rect_raw(rgba, width, height, stride_bytes,
                                  Rect{pen_x + gx * scale, pen_y + gy * scale, scale, scale}, color);
        }
        pen_x += kGlyphW * scale;
    }
}

void draw_text(RgbaImage& img, int x, int y, std::string_view text, Color color, int scale) {
    draw_text_rgba8(img.px.data(), img.width, img.height, std::size_t(img.width) * 4, x, y, text, color, scale);
}

void fill_rect(RgbaImage& img, Rect r, Color color) {
    fill_rect_raw(img.px.data(), img.width, img.height, std::size_t(img.width) * 4, r, color);
}

void stroke_rect(RgbaImage& img, Rect r, Color color, int t) {
    t = std::max(1, t);
    fill_rect(img, Rect{r.x, r.y, r.w, t}, color);
    fill_rect(img, Rect{r.x, r.y + r.h - t, r.w, t}, color);
    fill_rect(img, Rect{r.x, r.y + t, t, r.h - 2 * t}, color);
    fill_rect(img, Rect{r.x + r.w - t, r.y + t, t, r.h - 2 * t}, color);
}

namespace {

void put_u32(std::string& s, std::uint32_t v) {
    const char b[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
    s.append(b, 4);
}

void put_chunk(std::string& out, const char type[4], const std::string& data) {
    put_u32(out, std::uint32_t(data.size()));
    std::string body(type, 4);
    body += data;
    out += body;
    put_u32(out, std::uint32_t(crc32(0L, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
}

}  // namespace

void write_png_rgba8(const std::string& path, const RgbaImage& img,
                     const std::vector<std::pair<std::string, std::string>>& text) {
    if (img.width <= 0 || img.height <= 0 || img.px.size() != std::size_t(img.width) * std::size_t(img.height) * 4)
        throw UsageError("write_png_rgba8: empty or inconsistent image for " + path);
    for (const auto& [key, value] : text) {
        if (key.empty() || key.size() > 79 || key.find('\0') != std::string::npos ||
            value.find('\0') != std::string::npos)
            throw UsageError("write_png_rgba8: bad text chunk key '" + key + "'");
    }
    // Filter type 0 (none) per row: simple and deterministic.
    std::string raw;
    const std::size_t row_bytes = std::size_t(img.width) * 4;
    raw.reserve((row_bytes + 1) * std::size_t(img.height));
    for (int y = 0; y < img.height; ++y) {
        raw.push_back('\0');
        raw.append(reinterpret_cast<const char*>(img.at(0, y)), row_bytes);
    }
    uLongf zsize = compressBound(uLong(raw.size()));
    std::string z(zsize, '\0');
    if (compress2(reinterpret_cast<Bytef*>(z.data()), &zsize, reinterpret_cast<const Bytef*>(raw.data()),
                  uLong(raw.size()), 6) != Z_OK)
        throw std::runtime_error("write_png_rgba8: zlib failed for " + path);
    z.resize(zsize);

    std::string png("\x89PNG\r\n\x1a\n", 8);
    std::string ihdr;
    put_u32(ihdr, std::uint32_t(img.width));
    put_u32(ihdr, std::uint32_t(img.height));
    ihdr += std::string("\x08\x06\x00\x00\x00", 5);  // 8-bit, RGBA, deflate, adaptive filter, no interlace
    put_chunk(png, "IHDR", ihdr);
    for (const auto& [key, value] : text) put_chunk(png, "tEXt", key + std::string(1, '\0') + value);
    put_chunk(png, "IDAT", z);
    put_chunk(png, "IEND", "");
    write_text_atomically(path, png);
}

}  // namespace lt::ui
