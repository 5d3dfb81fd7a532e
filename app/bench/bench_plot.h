// Time-vs-error scatter plots for `lungtrack bench`, drawn on the CPU with the UI's bitmap
// font (app/ui/rgba_image.h), so the PNGs are deterministic and need no plotting library.
#pragma once
#include <string>
#include <vector>

namespace lt::bench {

struct PlotPoint {
    double x = 0.0, y = 0.0;  // non-finite or non-positive (on a log axis) points are listed, not drawn
    std::string label;
    int group = 0;            // colour and legend entry
    bool on_front = false;    // Pareto front: ringed and joined
};

struct PlotSpec {
    std::string title, x_label, y_label;
    bool log_x = true, log_y = true;
    std::vector<std::string> group_names;
    std::vector<PlotPoint> points;
};

// Writes a PNG (atomically). UsageError when no point can be drawn.
void write_scatter_png(const std::string& path, const PlotSpec& spec);

}  // namespace lt::bench
