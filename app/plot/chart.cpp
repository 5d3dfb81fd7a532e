#include "app/plot/chart.h"

#include <algorithm>
#include <cmath>

#include "app/plot/axis.h"

namespace lt::plot {
namespace {

void rgb(cairo_t* cr, Rgb c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

bool inside(const Axis& a, double v) { return v >= std::min(a.from, a.to) && v <= std::max(a.from, a.to); }

constexpr double kTitle = 9.5, kLabel = 8.0, kTick = 7.0, kLegendRow = 12.0;

struct Entry {
    std::string name;
    Rgb color;
    int kind;  // 0 line, 1 dashed line, 2 box, 3 dots, 4 line with dots
};

// The legend: series with something drawn, then the named reference lines.
std::vector<Entry> legend_entries(const Chart& c) {
    std::vector<Entry> entries;
    if (!c.legend) return entries;
    for (const Series& s : c.series)
        if (!s.name.empty() && drawn_points(c, s) > 0)
            entries.push_back({s.name, s.color, s.mark == Mark::Line ? 0 : s.mark == Mark::Bars ? 2 : s.mark == Mark::Dots ? 3 : 4});
    for (const RefLine& l : c.lines)
        if (!l.name.empty()) entries.push_back({l.name, l.color, 1});
    return entries;
}

}  // namespace

void set_font(cairo_t* cr, Font f, double size) {
    cairo_select_font_face(cr, f == Font::Mono ? "DejaVu Sans Mono" : "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           f == Font::SansBold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
}

double text_width(cairo_t* cr, const std::string& s) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    return e.x_advance;
}

double draw_text(cairo_t* cr, double x, double y, const std::string& s, double align, Rgb c) {
    const double w = text_width(cr, s);
    rgb(cr, c);
    cairo_move_to(cr, x - align * w, y);
    cairo_show_text(cr, s.c_str());
    cairo_new_path(cr);
    return w;
}

std::vector<std::string> wrap_text(cairo_t* cr, const std::string& s, double width) {
    std::vector<std::string> lines;
    std::string line, word;
    auto flush_word = [&]() {
        if (word.empty()) return;
        const std::string cand = line.empty() ? word : line + " " + word;
        if (text_width(cr, cand) <= width || line.empty()) {
            line = cand;
        } else {
            lines.push_back(line);
            line = word;
        }
        while (text_width(cr, line) > width && line.size() > 1) {  // one word wider than the box
            std::size_t k = line.size() - 1;
            while (k > 1 && text_width(cr, line.substr(0, k)) > width) --k;
            lines.push_back(line.substr(0, k));
            line = line.substr(k);
        }
        word.clear();
    };
    for (char ch : s) {
        if (ch == ' ' || ch == '\n') {
            flush_word();
            if (ch == '\n') lines.push_back(line), line.clear();
        } else {
            word += ch;
        }
    }
    flush_word();
    if (!line.empty() || lines.empty()) lines.push_back(line);
    return lines;
}

std::size_t drawn_points(const Chart& c, const Series& s) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
        n += std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && inside(c.x, s.x[i]) && inside(c.y, s.y[i]);
    return n;
}

Frame chart_frame(const Chart& c, Box o) {
    const double left = 44, right = 8, top = c.title.empty() ? 6 : 16;
    const double bottom = 28 + (legend_entries(c).empty() ? 0.0 : kLegendRow);  // a legend row under the axis label
    Frame f;
    f.area = Box{o.x + left, o.y + top, std::max(1.0, o.w - left - right), std::max(1.0, o.h - top - bottom)};
    f.x = c.x;
    f.y = c.y;
    if (f.x.to == f.x.from) f.x.to = f.x.from + 1.0;
    if (f.y.to == f.y.from) f.y.to = f.y.from + 1.0;
    return f;
}

namespace {

// Title, grid, ticks with their labels, axis labels.
void draw_axes(cairo_t* cr, const Chart& c, const Frame& f, Box outer) {
    const Box& a = f.area;
    if (!c.title.empty()) {
        set_font(cr, Font::SansBold, kTitle);
        draw_text(cr, a.x, outer.y + 10, c.title);
    }
    set_font(cr, Font::Sans, kTick);
    double xstep = 1, ystep = 1;
    const auto xt = nice_ticks(f.x.from, f.x.to, std::max(2, int(a.w / 55)), &xstep);
    const auto yt = nice_ticks(f.y.from, f.y.to, std::max(2, int(a.h / 28)), &ystep);
    cairo_set_line_width(cr, 0.4);
    for (double v : xt) {
        const double X = f.px(v);
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.9);
        cairo_move_to(cr, X, a.y), cairo_line_to(cr, X, a.y + a.h), cairo_stroke(cr);
        rgb(cr, colors::kText);
        cairo_move_to(cr, X, a.y + a.h), cairo_line_to(cr, X, a.y + a.h + 3), cairo_stroke(cr);
        draw_text(cr, X, a.y + a.h + 11, tick_label(v, xstep), 0.5);
    }
    for (double v : yt) {
        const double Y = f.py(v);
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.9);
        cairo_move_to(cr, a.x, Y), cairo_line_to(cr, a.x + a.w, Y), cairo_stroke(cr);
        rgb(cr, colors::kText);
        cairo_move_to(cr, a.x - 3, Y), cairo_line_to(cr, a.x, Y), cairo_stroke(cr);
        draw_text(cr, a.x - 4, Y + 2.5, tick_label(v, ystep), 1.0);
    }
    set_font(cr, Font::Sans, kLabel);
    draw_text(cr, a.x + a.w / 2, a.y + a.h + 23, c.x.label, 0.5);
    cairo_save(cr);
    cairo_translate(cr, outer.x + 9, a.y + a.h / 2);
    cairo_rotate(cr, -M_PI / 2);
    draw_text(cr, 0, 0, c.y.label, 0.5);
    cairo_restore(cr);
}

void draw_ref_line(cairo_t* cr, const RefLine& l, const Frame& f) {
    const Box& a = f.area;
    rgb(cr, l.color);
    cairo_set_line_width(cr, 0.9);
    const double dash[2] = {4, 2.5};
    cairo_set_dash(cr, dash, 2, 0);
    if (l.vertical) cairo_move_to(cr, f.px(l.value), a.y), cairo_line_to(cr, f.px(l.value), a.y + a.h);
    else cairo_move_to(cr, a.x, f.py(l.value)), cairo_line_to(cr, a.x + a.w, f.py(l.value));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
}

// Bars from zero (or the axis' bottom when zero is off it), white-edged.
void draw_bars(cairo_t* cr, const Series& s, const Frame& f) {
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || s.y[i] == 0) continue;
        const double x0 = f.px(s.x[i] - s.bar_width / 2), x1 = f.px(s.x[i] + s.bar_width / 2);
        const double y0 = f.py(std::max(std::min(f.y.from, f.y.to), 0.0)), y1 = f.py(s.y[i]);
        cairo_rectangle(cr, std::min(x0, x1), std::min(y0, y1), std::abs(x1 - x0), std::abs(y1 - y0));
    }
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_set_line_width(cr, 0.3);
    cairo_stroke(cr);
}

// Polylines over the runs axis.h allows (an isolated frame: a dot, not an invisible line).
void draw_lines(cairo_t* cr, const Chart& c, const Series& s, const Frame& f) {
    cairo_set_line_width(cr, s.line_width);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (const Run& r : segment_runs(s.x, s.y, s.frame, c.max_join_dx)) {
        if (r.end - r.begin == 1) {
            cairo_arc(cr, f.px(s.x[r.begin]), f.py(s.y[r.begin]), s.line_width, 0, 2 * M_PI);
            cairo_fill(cr);
            continue;
        }
        cairo_move_to(cr, f.px(s.x[r.begin]), f.py(s.y[r.begin]));
        for (std::size_t i = r.begin + 1; i < r.end; ++i) cairo_line_to(cr, f.px(s.x[i]), f.py(s.y[i]));
        cairo_stroke(cr);
    }
}

void draw_dots(cairo_t* cr, const Series& s, const Frame& f) {
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
            cairo_rectangle(cr, f.px(s.x[i]) - s.dot_size / 2, f.py(s.y[i]) - s.dot_size / 2, s.dot_size, s.dot_size);
    cairo_fill(cr);
}

// Legend: one row under the x-axis label, never over the data.
void draw_legend(cairo_t* cr, const Chart& c, const Frame& f) {
    const Box& a = f.area;
    set_font(cr, Font::Sans, kTick);
    double lx = a.x;
    const double ly = a.y + a.h + 23 + kLegendRow - 1;
    for (const Entry& e : legend_entries(c)) {
        rgb(cr, e.color);
        if (e.kind == 2) {
            cairo_rectangle(cr, lx, ly - 5.5, 12, 6);
            cairo_fill(cr);
        } else if (e.kind == 3) {
            cairo_rectangle(cr, lx + 4.8, ly - 3.7, 2.4, 2.4);
            cairo_fill(cr);
        } else {
            cairo_set_line_width(cr, 1.3);
            const double dash[2] = {3, 2};
            if (e.kind == 1) cairo_set_dash(cr, dash, 2, 0);
            cairo_move_to(cr, lx, ly - 2.5), cairo_line_to(cr, lx + 12, ly - 2.5), cairo_stroke(cr);
            cairo_set_dash(cr, nullptr, 0, 0);
            if (e.kind == 4) cairo_rectangle(cr, lx + 4.8, ly - 3.7, 2.4, 2.4), cairo_fill(cr);
        }
        lx += 16 + draw_text(cr, lx + 16, ly, e.name) + 14;
    }
}

}  // namespace

void draw_chart(cairo_t* cr, const Chart& c, Box outer) {
    const Frame f = chart_frame(c, outer);
    const Box& a = f.area;
    cairo_save(cr);
    draw_axes(cr, c, f, outer);
    // Data, clipped to the plot area.
    cairo_save(cr);
    cairo_rectangle(cr, a.x, a.y, a.w, a.h);
    cairo_clip(cr);
    for (const RefLine& l : c.lines) draw_ref_line(cr, l, f);
    for (const Series& s : c.series) {
        rgb(cr, s.color);
        if (s.mark == Mark::Bars) {
            draw_bars(cr, s, f);
            continue;
        }
        if (s.mark == Mark::Line || s.mark == Mark::LineAndDots) draw_lines(cr, c, s, f);
        if (s.mark == Mark::Dots || s.mark == Mark::LineAndDots) draw_dots(cr, s, f);
    }
    cairo_restore(cr);
    cairo_set_source_rgb(cr, 0.25, 0.25, 0.28);
    cairo_set_line_width(cr, 0.6);
    cairo_rectangle(cr, a.x, a.y, a.w, a.h);
    cairo_stroke(cr);
    draw_legend(cr, c, f);
    cairo_restore(cr);
}

}  // namespace lt::plot
