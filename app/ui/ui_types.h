// Plain value types shared by the UI core, its GL backend and the CPU image helpers.
#pragma once
#include <cstdint>

namespace lt::ui {

struct Color {
    std::uint8_t r = 0, g = 0, b = 0, a = 255;
    bool operator==(const Color&) const = default;
};

// Integer rectangle in framebuffer pixels: (x, y) top-left, w x h.
struct Rect {
    int x = 0, y = 0, w = 0, h = 0;
    bool contains(int px, int py) const { return px >= x && py >= y && px < x + w && py < y + h; }
    bool empty() const { return w <= 0 || h <= 0; }
    Rect intersect(const Rect& o) const {
        const int x0 = x > o.x ? x : o.x, y0 = y > o.y ? y : o.y;
        const int x1 = (x + w) < (o.x + o.w) ? (x + w) : (o.x + o.w);
        const int y1 = (y + h) < (o.y + o.h) ? (y + h) : (o.y + o.h);
        return (x1 <= x0 || y1 <= y0) ? Rect{x0, y0, 0, 0} : Rect{x0, y0, x1 - x0, y1 - y0};
    }
    bool operator==(const Rect&) const = default;
};

}  // namespace lt::ui
