// The bitmap font compiled into the binary: ASCII 32..126 in 8x16 pixel cells, scaled by whole
// pixels. The UI core only needs text_width_px / text_height_px; the GL backend uploads the
// atlas; reports burn text with draw_text_rgba8 (text_raster.h), so screen and files agree.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

namespace lt::ui {

inline constexpr int kGlyphW = 8;   // cell width, pixels at scale 1 (glyph plus spacing)
inline constexpr int kGlyphH = 16;  // cell height (line height) at scale 1
inline constexpr int kFirstChar = 32;
inline constexpr int kLastChar = 126;
inline constexpr int kGlyphCount = kLastChar - kFirstChar + 1;

// 16 rows of one glyph, bit 7 of each byte = leftmost pixel. Characters outside 32..126
// draw as '?'. The table is parsed once (thread-safe) and throws std::logic_error if the
// data in font_glyphs.cpp is malformed (a build defect, caught by the tests).
const std::array<std::uint8_t, kGlyphH>& glyph_rows(char c);
inline bool glyph_pixel(char c, int x, int y) {
    if (x < 0 || x >= kGlyphW || y < 0 || y >= kGlyphH) return false;
    return (glyph_rows(c)[std::size_t(y)] >> (7 - x)) & 1u;
}

// Size of a text block at `scale` (>= 1); '\n' starts a new line.
int text_width_px(std::string_view text, int scale = 1);
int text_height_px(std::string_view text, int scale = 1);
inline int line_height_px(int scale = 1) { return kGlyphH * scale; }

// One-channel coverage atlas (0 or 255) for the GL backend: glyph g = c - 32 sits at
// ((g % columns) * 8, (g / columns) * 16). The texel at (width-1, height-1) is solid, so
// filled rectangles can sample it and share the text batch.
struct FontAtlas {
    int width = 0, height = 0, columns = 0;
    std::vector<std::uint8_t> coverage;  // row-major, row 0 first
    int solid_x = 0, solid_y = 0;
};
FontAtlas make_font_atlas();

}  // namespace lt::ui
