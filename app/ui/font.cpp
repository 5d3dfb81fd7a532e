#include "app/ui/font.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "app/ui/font_glyph_source.h"

namespace lt::ui {
namespace {

constexpr int kMaxSourceRows = 13;
constexpr int kTopPad = 1;  // source row 0 lands on cell row 1: ascenders clear the line above

using GlyphTable = std::array<std::array<std::uint8_t, kGlyphH>, kGlyphCount>;

GlyphTable parse_glyphs() {
    GlyphTable table{};
    const std::string src = detail::kGlyphSource;
    int current = -1, rows = 0, expected = kFirstChar;
    std::size_t pos = 0;
    while (pos <= src.size()) {
        std::size_t end = src.find('\n', pos);
        if (end == std::string::npos) end = src.size();
        const std::string line = src.substr(pos, end - pos);
        pos = end + 1;
        if (line.empty()) continue;
        if (line.rfind("= ", 0) == 0) {
            const char c = line == "= (space)" ? ' ' : (line.size() == 3 ? line[2] : '\0');
            if (int(static_cast<unsigned char>(c)) != expected)
                throw std::logic_error("font: glyph header '" + line + "' out of order, expected code " +
                                       std::to_string(expected));
            current = expected - kFirstChar;
            ++expected;
            rows = 0;
            continue;
        }
        if (current < 0) throw std::logic_error("font: row before the first glyph header");
        if (rows >= kMaxSourceRows) throw std::logic_error("font: glyph " + std::to_string(current + kFirstChar) + " has too many rows");
        if (line.size() > std::size_t(kGlyphW)) throw std::logic_error("font: row wider than the cell: " + line);
        std::uint8_t bits = 0;
        for (std::size_t x = 0; x < line.size(); ++x) {
            if (line[x] == '#') bits |= std::uint8_t(0x80u >> x);
            else if (line[x] != '.') throw std::logic_error("font: bad character in row: " + line);
        }
        table[std::size_t(current)][std::size_t(rows + kTopPad)] = bits;
        ++rows;
    }
    if (expected != kLastChar + 1) throw std::logic_error("font: glyph table ends early");
    return table;
}

const GlyphTable& glyphs() {
    static const GlyphTable table = parse_glyphs();
    return table;
}

}  // namespace

const std::array<std::uint8_t, kGlyphH>& glyph_rows(char c) {
    int code = static_cast<unsigned char>(c);
    if (code < kFirstChar || code > kLastChar) code = '?';
    return glyphs()[std::size_t(code - kFirstChar)];
}

int text_width_px(std::string_view text, int scale) {
    std::size_t longest = 0, run = 0;
    for (char c : text) {
        if (c == '\n') run = 0;
        else longest = std::max(longest, ++run);
    }
    return int(longest) * kGlyphW * std::max(1, scale);
}

int text_height_px(std::string_view text, int scale) {
    if (text.empty()) return 0;
    const int lines = 1 + int(std::count(text.begin(), text.end(), '\n'));
    return lines * kGlyphH * std::max(1, scale);
}

FontAtlas make_font_atlas() {
    FontAtlas a;
    a.columns = 16;
    const int grid_rows = (kGlyphCount + a.columns - 1) / a.columns;  // 6; the last cell row has room
    a.width = a.columns * kGlyphW;
    a.height = grid_rows * kGlyphH;
    a.coverage.assign(std::size_t(a.width) * std::size_t(a.height), 0);
    for (int g = 0; g < kGlyphCount; ++g) {
        const int ox = (g % a.columns) * kGlyphW, oy = (g / a.columns) * kGlyphH;
        for (int y = 0; y < kGlyphH; ++y)
            for (int x = 0; x < kGlyphW; ++x)
                if (glyph_pixel(char(g + kFirstChar), x, y))
                    a.coverage[std::size_t(oy + y) * std::size_t(a.width) + std::size_t(ox + x)] = 255;
    }
    // 95 glyphs fill 5 full rows and 15 cells of the sixth: the last cell is free for the solid texel.
    a.solid_x = a.width - 1;
    a.solid_y = a.height - 1;
    a.coverage[std::size_t(a.solid_y) * std::size_t(a.width) + std::size_t(a.solid_x)] = 255;
    return a;
}

}  // namespace lt::ui
