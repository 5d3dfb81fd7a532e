#include "app/plot/scatter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/plot/axis.h"
#include "app/ui/font.h"
#include "app/ui/rgba_image.h"
#include "core/errors.h"

namespace lt::plot {
namespace {

using ui::Color;
using ui::RgbaImage;

constexpr int kW = 1080, kH = 620, kLeft = 90, kRight = 330, kTop = 44, kBottom = 58;
constexpr Color kInk{30, 30, 36, 255}, kGrid{225, 225, 230, 255}, kFront{200, 30, 30, 255};
constexpr Color kGroup[] = {{31, 119, 180, 255}, {255, 127, 14, 255}, {44, 160, 44, 255}, {148, 103, 189, 255},
                            {140, 86, 75, 255},  {227, 119, 194, 255}, {127, 127, 127, 255}, {23, 190, 207, 255}};

void put(RgbaImage& img, int x, int y, Color c) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    std::uint8_t* p = img.at(x, y);
    p[0] = c.r, p[1] = c.g, p[2] = c.b, p[3] = 255;
}

void line(RgbaImage& img, double x0, double y0, double x1, double y1, Color c, int thick = 1) {
    const int n = int(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))) + 1;
    for (int i = 0; i <= n; ++i) {
        const double t = double(i) / n;
        const int x = int(std::lround(x0 + t * (x1 - x0))), y = int(std::lround(y0 + t * (y1 - y0)));
        for (int d = 0; d < thick; ++d) put(img, x, y + d, c);
    }
}

// Maps data to pixels on a linear or log axis, padded so points do not sit on the frame.
struct ScatterAxis {
    bool log = true;
    double lo = 0, hi = 1;
    int p0 = 0, p1 = 1;  // pixel of lo, hi
    double t(double v) const { return log ? std::log10(v) : v; }
    double px(double v) const { return p0 + (t(v) - lo) / (hi - lo) * (p1 - p0); }
    void fit(const std::vector<double>& vals) {
        double a = INFINITY, b = -INFINITY;
        for (double v : vals) a = std::min(a, t(v)), b = std::max(b, t(v));
        if (!(b > a)) a -= 0.5, b += 0.5;
        const double pad = 0.08 * (b - a);
        lo = a - pad, hi = b + pad;
    }
};

struct Tick {
    double value;
    std::string text;
};

// Ticks inside [lo, hi]: decades (with 2 and 5 when few) on a log axis, the charts' 1/2/5 steps
// on a linear one.
std::vector<Tick> ticks(const ScatterAxis& a) {
    std::vector<Tick> out;
    if (!a.log) {
        double step = 1.0;
        for (double v : nice_ticks(a.lo, a.hi, 6, &step)) out.push_back({v, tick_label(v, step)});
        return out;
    }
    const int d0 = int(std::floor(a.lo)), d1 = int(std::ceil(a.hi));
    const bool fine = d1 - d0 <= 3;
    for (int d = d0; d <= d1; ++d)
        for (double m : fine ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
            const double v = m * std::pow(10.0, d);
            if (std::log10(v) < a.lo || std::log10(v) > a.hi) continue;
            char b[32];
            std::snprintf(b, sizeof b, v < 1e-3 || v >= 1e5 ? "%.0e" : "%g", v);
            out.push_back({v, b});
        }
    return out;
}

bool drawable(const ScatterPoint& p, const ScatterSpec& s) {
    return std::isfinite(p.x) && std::isfinite(p.y) && (!s.log_x || p.x > 0) && (!s.log_y || p.y > 0);
}

// Grid, tick labels, frame, title and axis labels.
void draw_axes(RgbaImage& img, const ScatterSpec& spec, const ScatterAxis& ax, const ScatterAxis& ay) {
    for (const Tick& t : ticks(ax)) {
        const double x = ax.px(t.value);
        line(img, x, kTop, x, kH - kBottom, kGrid);
        ui::draw_text(img, int(x) - ui::text_width_px(t.text) / 2, kH - kBottom + 6, t.text, kInk);
    }
    for (const Tick& t : ticks(ay)) {
        const double y = ay.px(t.value);
        line(img, kLeft, y, kW - kRight, y, kGrid);
        ui::draw_text(img, kLeft - 6 - ui::text_width_px(t.text), int(y) - 8, t.text, kInk);
    }
    ui::stroke_rect(img, ui::Rect{kLeft, kTop, kW - kRight - kLeft, kH - kBottom - kTop}, kInk, 1);
    ui::draw_text(img, kLeft, 4, spec.title, kInk);
    const std::string xl = spec.x_label + (spec.log_x ? " (log)" : "");
    ui::draw_text(img, kLeft + (kW - kRight - kLeft - ui::text_width_px(xl)) / 2, kH - 26, xl, kInk);
    const std::string yl = spec.y_label + (spec.log_y ? " (log)" : "");
    ui::draw_text(img, 8, kTop - 18 > 0 ? kTop - 18 : 0, yl, kInk);
}

// The Pareto front, joined in order of time.
void draw_front(RgbaImage& img, const ScatterSpec& spec, const ScatterAxis& ax, const ScatterAxis& ay) {
    std::vector<const ScatterPoint*> front;
    for (const ScatterPoint& p : spec.points)
        if (p.on_front && drawable(p, spec)) front.push_back(&p);
    std::sort(front.begin(), front.end(), [](auto* a, auto* b) { return a->x < b->x; });
    for (std::size_t i = 1; i < front.size(); ++i)
        line(img, ax.px(front[i - 1]->x), ay.px(front[i - 1]->y), ax.px(front[i]->x), ay.px(front[i]->y), kFront, 2);
}

// Where labels may go: inside the frame, over no point and no earlier label.
struct LabelSpace {
    ui::Rect frame{kLeft + 1, kTop + 1, kW - kRight - kLeft - 2, kH - kBottom - kTop - 2};
    std::vector<ui::Rect> taken;
    bool free_at(const ui::Rect& r) const {
        if (r.intersect(frame) != r) return false;
        for (const ui::Rect& t : taken)
            if (!r.intersect(t).empty()) return false;
        return true;
    }
};

// A label beside the point at (x, y) where it fits; else a number there (the legend names it).
void place_label(RgbaImage& img, LabelSpace& space, int x, int y, const std::string& label, std::vector<std::string>& footnotes) {
    const int w = ui::text_width_px(label), h = ui::line_height_px();
    const ui::Rect tries[] = {{x + 9, y - 8, w, h},      {x - 9 - w, y - 8, w, h},  {x - w / 2, y - 10 - h, w, h},
                              {x - w / 2, y + 10, w, h}, {x + 9, y - 8 - h, w, h},  {x + 9, y + 8, w, h},
                              {x - 9 - w, y - 8 - h, w, h}, {x - 9 - w, y + 8, w, h}, {x + 9, y - 8 - 2 * h, w, h},
                              {x + 9, y + 8 + h, w, h}};
    for (const ui::Rect& r : tries)
        if (space.free_at(r)) {
            ui::draw_text(img, r.x, r.y, label, kInk);
            space.taken.push_back(r);
            return;
        }
    const std::string tag = std::to_string(footnotes.size() + 1);
    const int tw = ui::text_width_px(tag);
    const ui::Rect spots[] = {{x + 8, y - 8, tw, h}, {x - 8 - tw, y - 8, tw, h}, {x - tw / 2, y - 8 - h, tw, h},
                              {x - tw / 2, y + 8, tw, h}};
    ui::Rect at = spots[0];  // crowded everywhere: overlap the first spot rather than hide it
    for (const ui::Rect& r : spots)
        if (space.free_at(r)) {
            at = r;
            break;
        }
    ui::draw_text(img, at.x, at.y, tag, kInk);
    space.taken.push_back(at);
    footnotes.push_back(tag + ": " + label);
}

// Points, then their labels placed greedily; returns the footnotes of the labels that became numbers.
std::vector<std::string> draw_points(RgbaImage& img, const ScatterSpec& spec, const ScatterAxis& ax, const ScatterAxis& ay) {
    LabelSpace space;
    std::vector<std::pair<int, int>> centre(spec.points.size(), {0, 0});
    for (std::size_t i = 0; i < spec.points.size(); ++i) {
        const ScatterPoint& p = spec.points[i];
        if (!drawable(p, spec)) continue;
        const int x = int(std::lround(ax.px(p.x))), y = int(std::lround(ay.px(p.y)));
        centre[i] = {x, y};
        const Color c = kGroup[std::size_t(std::max(0, p.group)) % std::size(kGroup)];
        ui::fill_rect(img, ui::Rect{x - 4, y - 4, 9, 9}, c);
        if (p.on_front) ui::stroke_rect(img, ui::Rect{x - 7, y - 7, 15, 15}, kFront, 2);
        space.taken.push_back(ui::Rect{x - 7, y - 7, 15, 15});
    }
    std::vector<std::string> footnotes;
    for (std::size_t i = 0; i < spec.points.size(); ++i)
        if (drawable(spec.points[i], spec))
            place_label(img, space, centre[i].first, centre[i].second, spec.points[i].label, footnotes);
    return footnotes;
}

// The legend at the right: groups, the front, the numbered labels, the points not drawn.
void draw_legend(RgbaImage& img, const ScatterSpec& spec, const std::vector<std::string>& footnotes) {
    int ly = kTop + 4;
    const int lx = kW - kRight + 14;
    for (std::size_t g = 0; g < spec.group_names.size(); ++g) {
        if (spec.group_names[g].empty()) continue;  // a colour no row of this plot uses
        ui::fill_rect(img, ui::Rect{lx, ly + 4, 9, 9}, kGroup[g % std::size(kGroup)]);
        ui::draw_text(img, lx + 14, ly, spec.group_names[g], kInk);
        ly += 20;
    }
    ui::stroke_rect(img, ui::Rect{lx - 3, ly + 1, 15, 15}, kFront, 2);
    ui::draw_text(img, lx + 16, ly, "Pareto front", kInk);
    ly += 28;
    for (const std::string& f : footnotes) {
        ui::draw_text(img, lx, ly, f.size() > 38 ? f.substr(0, 37) + "~" : f, kInk);
        ly += 18;
    }
    ly += footnotes.empty() ? 0 : 10;
    // Points that could not be drawn are named, not silently dropped.
    for (const ScatterPoint& p : spec.points)
        if (!drawable(p, spec)) {
            ui::draw_text(img, lx, ly, "not drawn: " + p.label, kInk);
            ly += 18;
        }
}

}  // namespace

void write_scatter_png(const std::string& path, const ScatterSpec& spec) {
    std::vector<double> xs, ys;
    for (const ScatterPoint& p : spec.points)
        if (drawable(p, spec)) xs.push_back(p.x), ys.push_back(p.y);
    if (xs.empty()) throw UsageError("plot '" + spec.title + "': no point to draw");
    ScatterAxis ax{spec.log_x}, ay{spec.log_y};
    ax.fit(xs), ay.fit(ys);
    ax.p0 = kLeft, ax.p1 = kW - kRight;
    ay.p0 = kH - kBottom, ay.p1 = kTop;

    RgbaImage img(kW, kH, Color{255, 255, 255, 255});
    draw_axes(img, spec, ax, ay);
    draw_front(img, spec, ax, ay);
    draw_legend(img, spec, draw_points(img, spec, ax, ay));
    ui::write_png_rgba8(path, img, {{"Software", "lungtrack bench"}});
}

}  // namespace lt::plot
