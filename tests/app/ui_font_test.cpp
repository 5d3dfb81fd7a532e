// The bitmap font: table shape, glyph distinctness, metrics, atlas, CPU text burning, PNG out.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <set>

#include <OpenImageIO/imageio.h>

#include "app/ui/font.h"
#include "app/ui/rgba_image.h"
#include "support/test_support.h"

namespace lt::ui {
namespace {

TEST(UiFont, EveryPrintableGlyphHasInkAndSpaceIsEmpty) {
    for (int c = kFirstChar; c <= kLastChar; ++c) {
        int ink = 0;
        for (std::uint8_t row : glyph_rows(char(c))) ink += __builtin_popcount(row);
        if (c == ' ') EXPECT_EQ(ink, 0);
        else if (!(ink > 0)) ADD_FAILURE() << "glyph " << c << " is blank";
    }
}

TEST(UiFont, GlyphsArePairwiseDistinct) {
    std::set<std::array<std::uint8_t, kGlyphH>> seen;
    for (int c = kFirstChar; c <= kLastChar; ++c)
        if (!seen.insert(glyph_rows(char(c))).second) ADD_FAILURE() << "glyph " << char(c) << " duplicates another";
    EXPECT_EQ(seen.size(), std::size_t(kGlyphCount));
}

TEST(UiFont, OutOfRangeCharactersDrawAsQuestionMark) {
    EXPECT_EQ(glyph_rows('\x01'), glyph_rows('?'));
    EXPECT_EQ(glyph_rows('\xe9'), glyph_rows('?'));
    EXPECT_NE(glyph_rows('A'), glyph_rows('?'));
}

TEST(UiFont, CapitalsAreTenRowsTallFromRowOne) {
    // The source rows 0..9 of 'H' land on cell rows 1..10: rows 0 and 11..15 are empty.
    const auto& h = glyph_rows('H');
    EXPECT_EQ(h[0], 0);
    for (int y = 1; y <= 10; ++y) EXPECT_NE(h[std::size_t(y)], 0) << y;
    for (int y = 11; y < kGlyphH; ++y) EXPECT_EQ(h[std::size_t(y)], 0) << y;
    // Descenders reach below the baseline.
    EXPECT_NE(glyph_rows('g')[12], 0);
}

TEST(UiFont, TextMetricsScaleByWholePixels) {
    EXPECT_EQ(text_width_px("abc"), 24);
    EXPECT_EQ(text_height_px("abc"), 16);
    EXPECT_EQ(text_width_px("ab\nabcd"), 32);
    EXPECT_EQ(text_height_px("ab\nabcd"), 32);
    EXPECT_EQ(text_width_px("abc", 3), 72);
    EXPECT_EQ(text_height_px("", 2), 0);
}

TEST(UiFont, AtlasHoldsEveryGlyphAndASolidTexel) {
    const FontAtlas a = make_font_atlas();
    ASSERT_EQ(a.coverage.size(), std::size_t(a.width) * std::size_t(a.height));
    for (int g = 0; g < kGlyphCount; ++g) {
        const int ox = (g % a.columns) * kGlyphW, oy = (g / a.columns) * kGlyphH;
        for (int y = 0; y < kGlyphH; ++y)
            for (int x = 0; x < kGlyphW; ++x) {
                const bool want = glyph_pixel(char(g + kFirstChar), x, y);
                const bool got = a.coverage[std::size_t(oy + y) * std::size_t(a.width) + std::size_t(ox + x)] == 255;
                if (want != got) {
                    ADD_FAILURE() << "atlas mismatch glyph " << g << " at " << x << "," << y;
                    return;
                }
            }
    }
    EXPECT_EQ(a.coverage[std::size_t(a.solid_y) * std::size_t(a.width) + std::size_t(a.solid_x)], 255);
}

TEST(UiTextRaster, BurnsGlyphPixelsAtScale) {
    RgbaImage img(64, 48, Color{0, 0, 0, 255});
    const int x0 = 10, y0 = 5, s = 2;
    draw_text(img, x0, y0, "Rx", Color{255, 200, 0, 255}, s);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            bool want = false;
            const int cx = (x - x0), cy = (y - y0);
            if (cx >= 0 && cy >= 0 && cy < kGlyphH * s && cx < 2 * kGlyphW * s) {
                const char ch = cx < kGlyphW * s ? 'R' : 'x';
                want = glyph_pixel(ch, (cx % (kGlyphW * s)) / s, cy / s);
            }
            const std::uint8_t* p = img.at(x, y);
            const bool lit = p[0] == 255 && p[1] == 200 && p[2] == 0;
            const bool dark = p[0] == 0 && p[1] == 0 && p[2] == 0;
            if (want ? !lit : !dark) {
                ADD_FAILURE() << "pixel " << x << "," << y << " want " << want;
                return;
            }
        }
}

TEST(UiTextRaster, BlendsAndClipsAtTheEdges) {
    RgbaImage img(8, 8, Color{0, 0, 0, 255});
    // Mostly outside: must not write out of bounds (ASan/valgrind would catch), must draw what is inside.
    draw_text(img, -5, -7, "##", Color{255, 255, 255, 128});
    int lit = 0;
    for (std::size_t i = 0; i < img.px.size(); i += 4)
        if (img.px[i] != 0) {
            ++lit;
            EXPECT_EQ(img.px[i], 128);  // (255*128 + 0*127 + 127) / 255
        }
    int want = 0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) want += glyph_pixel('#', x + 5, y + 7) || glyph_pixel('#', x + 5 - 8, y + 7);
    EXPECT_EQ(lit, want);
    EXPECT_GT(want, 0);
}

TEST(UiPng, RoundTripsThroughAnIndependentDecoderWithTextChunks) {
    const std::string dir = lt::test::scratch_dir("ui_png");
    RgbaImage img(5, 3, Color{0, 0, 0, 255});
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x) {
            std::uint8_t* p = img.at(x, y);
            p[0] = std::uint8_t(x * 50), p[1] = std::uint8_t(y * 100), p[2] = std::uint8_t(7 + x + y), p[3] = std::uint8_t(255 - x);
        }
    const std::string path = dir + "/t.png";
    write_png_rgba8(path, img, {{"Software", "lungtrack test"}});
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // compare stored values, not premultiplied ones
    auto in = OIIO::ImageInput::open(path, &config);
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    ASSERT_EQ(spec.width, 5);
    ASSERT_EQ(spec.height, 3);
    ASSERT_EQ(spec.nchannels, 4);
    EXPECT_EQ(spec.get_string_attribute("Software"), "lungtrack test");
    std::vector<std::uint8_t> back(5 * 3 * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, back.data()));
    EXPECT_EQ(back, img.px);
    EXPECT_THROW(write_png_rgba8(dir + "/bad.png", RgbaImage()), std::exception);
}

}  // namespace
}  // namespace lt::ui
