#include "app/workstation_layout.h"

#include <algorithm>
#include <cmath>

namespace lt {

WorkstationLayout WorkstationLayout::compute(int W, int H, int s, int cols, int rows) {
    WorkstationLayout L;
    const int panel_w = std::min(380 * s, W / 3);
    L.panel = ui::Rect{W - panel_w, 0, panel_w, H};
    const int left_w = W - panel_w;
    L.header = ui::Rect{0, 0, left_w, 26 * s};
    const int plot_h = std::min(2 * 150 * s + 3 * 4 * s, H / 3);
    L.plot_area = ui::Rect{0, H - plot_h, left_w, plot_h};
    L.image_area = ui::Rect{0, L.header.h, left_w, std::max(1, H - L.header.h - plot_h)};
    cols = std::max(1, cols);
    rows = std::max(1, rows);
    L.zoom = std::min(double(L.image_area.w) / cols, double(L.image_area.h) / rows);
    L.x0 = std::floor(L.image_area.x + (L.image_area.w - cols * L.zoom) / 2);
    L.y0 = std::floor(L.image_area.y + (L.image_area.h - rows * L.zoom) / 2);
    L.image_rect = L.to_screen(RectI{0, 0, cols, rows});
    return L;
}

ui::Rect WorkstationLayout::to_screen(const RectI& d) const {
    const int x = int(std::floor(x0 + d.x * zoom)), y = int(std::floor(y0 + d.y * zoom));
    const int x1 = int(std::floor(x0 + (d.x + d.w) * zoom)), y1 = int(std::floor(y0 + (d.y + d.h) * zoom));
    return ui::Rect{x, y, x1 - x, y1 - y};
}

void WorkstationLayout::point_to_screen(double c, double r, int& x, int& y) const {
    x = int(std::floor(x0 + (c + 0.5) * zoom));
    y = int(std::floor(y0 + (r + 0.5) * zoom));
}

}  // namespace lt
