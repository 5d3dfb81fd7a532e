// 8-bit RGBA images on the CPU: text burned in with the UI's bitmap font (so exported images
// and goldens match the screen pixel for pixel), simple shapes, and a PNG writer that can
// carry tEXt chunks (software version, input hashes) for QA reports.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "app/ui/ui_types.h"

namespace lt::ui {

struct RgbaImage {
    int width = 0, height = 0;
    std::vector<std::uint8_t> px;  // RGBA, row-major, row 0 at the top

    RgbaImage() = default;
    RgbaImage(int w, int h, Color fill = {0, 0, 0, 255});
    std::uint8_t* at(int x, int y) { return &px[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4]; }
    const std::uint8_t* at(int x, int y) const { return &px[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4]; }
};

// Text at top-left (x, y), each font pixel a scale x scale square, alpha-blended with
// `color`; '\n' starts a new line; clipped to the buffer. Works on any RGBA8 buffer
// (stride in bytes), e.g. a cv::Mat of CV_8UC4.
void draw_text_rgba8(std::uint8_t* rgba, int width, int height, std::size_t stride_bytes, int x, int y,
                     std::string_view text, Color color, int scale = 1);
void draw_text(RgbaImage& img, int x, int y, std::string_view text, Color color, int scale = 1);
void fill_rect(RgbaImage& img, Rect r, Color color);      // alpha-blended, clipped
void stroke_rect(RgbaImage& img, Rect r, Color color, int thickness = 1);

// PNG (8-bit RGBA, zlib), written atomically; `text` pairs become tEXt chunks (Latin-1 keys
// of 1..79 characters). UsageError for an empty image or a bad key.
void write_png_rgba8(const std::string& path, const RgbaImage& img,
                     const std::vector<std::pair<std::string, std::string>>& text = {});

}  // namespace lt::ui
