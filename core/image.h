// A 2D float image, row-major, row 0 first (for projections: the superior edge).
#pragma once
#include <cstddef>
#include <vector>

namespace lt {

struct ImageF {
    int width = 0;
    int height = 0;
    std::vector<float> px;

    ImageF() = default;
    ImageF(int w, int h, float fill = 0.0f) : width(w), height(h), px(std::size_t(w) * std::size_t(h), fill) {}

    float& at(int x, int y) { return px[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
    float at(int x, int y) const { return px[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
    bool empty() const { return width <= 0 || height <= 0; }
};

// Integer pixel rectangle: x, y is the top-left pixel, w x h pixels.
struct RectI {
    int x = 0, y = 0, w = 0, h = 0;
    bool empty() const { return w <= 0 || h <= 0; }
    bool contains(const RectI& o) const {
        return o.x >= x && o.y >= y && o.x + o.w <= x + w && o.y + o.h <= y + h;
    }
    bool contains_point(int px, int py) const { return px >= x && py >= y && px < x + w && py < y + h; }
    RectI intersect(const RectI& o) const;
    bool operator==(const RectI&) const = default;
};

inline RectI RectI::intersect(const RectI& o) const {
    int x0 = x > o.x ? x : o.x, y0 = y > o.y ? y : o.y;
    int x1 = (x + w) < (o.x + o.w) ? (x + w) : (o.x + o.w);
    int y1 = (y + h) < (o.y + o.h) ? (y + h) : (o.y + o.h);
    if (x1 <= x0 || y1 <= y0) return RectI{x0, y0, 0, 0};
    return RectI{x0, y0, x1 - x0, y1 - y0};
}

}  // namespace lt
