// Time-vs-error scatter plots (`lungtrack bench`): log or linear axes, groups by colour, the
// Pareto front ringed and joined, labels placed where they overlap nothing (numbered and named
// in the legend where they fit nowhere). Drawn on the CPU with the UI's bitmap font
// (app/ui/rgba_image.h), so the PNGs are deterministic; linear ticks are the charts' own
// (app/plot/axis.h nice_ticks).
#pragma once
#include <string>
#include <vector>

namespace lt::plot {

struct ScatterPoint {
    double x = 0.0, y = 0.0;  // non-finite or non-positive (on a log axis) points are listed, not drawn
    std::string label;
    int group = 0;            // colour and legend entry
    bool on_front = false;    // Pareto front: ringed and joined
};

struct ScatterSpec {
    std::string title, x_label, y_label;
    bool log_x = true, log_y = true;
    std::vector<std::string> group_names;
    std::vector<ScatterPoint> points;
};

// Writes a PNG (atomically). UsageError when no point can be drawn.
void write_scatter_png(const std::string& path, const ScatterSpec& spec);

}  // namespace lt::plot
