// The logic of honest plots, shared by the PDF report, its PNGs and the workstation: pure
// functions, no drawing. Angle axes follow the scan (scanners write angles that decrease and
// wrap, 90° down to −270°, or 0..360 modulo): the angles are unwrapped along the acquisition
// and the axis runs from the first to the last. Lines join only frames that are neighbours in
// time and never cross a wrap; ticks land on 1/2/5 steps.
#pragma once
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace lt::plot {

struct AngleAxis {
    std::vector<double> unwrapped_deg;  // one per input angle, continuous along the acquisition
    double start_deg = 0.0, end_deg = 1.0;  // axis left → right: the scan's own range and direction
    int direction = +1;                     // +1 angles increase during the scan, −1 they decrease
};

// `angles_deg` in acquisition order. Each step is taken modulo 360 into (−180°, 180°], so a
// written wrap (359.5 → 0, or −180 → 179.5) becomes a small step; the first angle is kept as
// written. Empty input gives an empty axis over [0, 1].
AngleAxis angle_axis(const std::vector<double>& angles_deg);

// break_before[i]: point i must not be joined to point i − 1. True when their frames are not
// neighbours in time (frame[i] != frame[i−1] + 1; `frame` empty: consecutive), when x jumps by
// more than max_dx (a wrap left in the data) or when either point is not finite (a gap).
// Always true for i = 0.
std::vector<bool> segment_breaks(const std::vector<double>& x, const std::vector<double>& y,
                                 const std::vector<int>& frame,
                                 double max_dx = std::numeric_limits<double>::infinity());

struct Run {
    std::size_t begin = 0, end = 0;  // [begin, end): a polyline of finite, joined points
};
// The polylines those breaks leave (runs of one point are dots).
std::vector<Run> segment_runs(const std::vector<double>& x, const std::vector<double>& y, const std::vector<int>& frame,
                              double max_dx = std::numeric_limits<double>::infinity());

// Index of the value nearest to v (a click on a plot); 0 for an empty list.
std::size_t nearest_index(const std::vector<double>& values, double v);

// Tick positions on 1, 2, 5 × 10^k steps inside [min(a, b), max(a, b)], about `target` of
// them, in increasing order; step_out gets the step. Empty when the range is not finite.
std::vector<double> nice_ticks(double a, double b, int target = 6, double* step_out = nullptr);
// A tick label with just enough decimals for `step` ("-270", "0.5", "1.25").
std::string tick_label(double value, double step);

// [lo, hi] of the finite values of every list, padded by `pad_fraction` of the span (at
// least min_pad). {0, 1} when nothing is finite.
struct Range {
    double lo = 0.0, hi = 1.0;
};
Range finite_range(const std::vector<const std::vector<double>*>& lists, double pad_fraction = 0.05, double min_pad = 0.5);

}  // namespace lt::plot
