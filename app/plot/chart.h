// Charts drawn with cairo (vector: the same calls make the PDF report's pages and the PNGs):
// a frame with ticks, tick labels, axis labels with units, series (lines broken where
// app/plot/axis.h says, markers, bars), threshold lines and a legend that lists only what was
// drawn. Coordinates are cairo user units (points on a PDF page, pixels on a PNG).
#pragma once
#include <cairo.h>

#include <limits>
#include <string>
#include <vector>

namespace lt::plot {

struct Rgb {
    double r = 0, g = 0, b = 0;
};
namespace colors {
inline constexpr Rgb kTracked{0.12, 0.35, 0.80}, kTruth{0.10, 0.60, 0.20}, kMarked{0.85, 0.10, 0.10},
    kAuto{0.95, 0.55, 0.05}, kOk{0.20, 0.65, 0.30}, kWeak{0.95, 0.65, 0.10}, kMissed{0.85, 0.12, 0.12},
    kGrey{0.55, 0.55, 0.55}, kText{0.10, 0.10, 0.12}, kThreshold{0.45, 0.10, 0.55};
}

enum class Mark { Line, Dots, LineAndDots, Bars };

struct Series {
    std::string name;            // legend text; empty: not in the legend
    std::vector<double> x, y;    // NaN: a gap
    std::vector<int> frame;      // frame index per point (lines join neighbours only); empty: consecutive
    Rgb color;
    Mark mark = Mark::Line;
    double line_width = 1.0;
    double dot_size = 2.0;       // side of a dot
    double bar_width = 1.0;      // Bars: width in x units, centred on x
};

struct RefLine {
    double value = 0.0;  // y for horizontal, x for vertical
    bool vertical = false;
    std::string name;    // legend text
    Rgb color = colors::kThreshold;
};

struct Axis {
    double from = 0.0, to = 1.0;  // left → right (bottom → top); may decrease (a scan from 90° to −270°)
    std::string label;            // with the unit: "gantry angle (deg)"
};

struct Chart {
    std::string title;
    Axis x, y;
    double max_join_dx = std::numeric_limits<double>::infinity();  // see segment_breaks
    std::vector<Series> series;
    std::vector<RefLine> lines;
    bool legend = true;
};

// How many points of a series land inside the chart's ranges (what the legend may name).
std::size_t drawn_points(const Chart& c, const Series& s);

struct Box {
    double x = 0, y = 0, w = 0, h = 0;
};
// Maps data to the plot area inside `outer` (room for labels taken off); usable by callers
// that draw their own marks over the same axes (the status strip).
struct Frame {
    Box area;
    Axis x, y;
    double px(double v) const { return area.x + (v - x.from) / (x.to - x.from) * area.w; }
    double py(double v) const { return area.y + area.h - (v - y.from) / (y.to - y.from) * area.h; }
};
Frame chart_frame(const Chart& c, Box outer);

// Text in the report's fonts (DejaVu Sans / Sans Mono through fontconfig; fonts-dejavu-core).
enum class Font { Sans, SansBold, Mono };
void set_font(cairo_t* cr, Font f, double size);
double text_width(cairo_t* cr, const std::string& s);
// Draws s with its baseline at y; align 0 left, 0.5 centre, 1 right. Returns its width.
double draw_text(cairo_t* cr, double x, double y, const std::string& s, double align = 0.0, Rgb c = colors::kText);
// Splits s into lines no wider than width (at spaces; long words broken).
std::vector<std::string> wrap_text(cairo_t* cr, const std::string& s, double width);

void draw_chart(cairo_t* cr, const Chart& c, Box outer);

}  // namespace lt::plot
