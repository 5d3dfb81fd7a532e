// The glyph table as text (font_glyphs.cpp); parsed and checked by font.cpp.
#pragma once

namespace lt::ui::detail {
extern const char* const kGlyphSource;
}  // namespace lt::ui::detail
