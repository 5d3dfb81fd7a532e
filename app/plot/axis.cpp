#include "app/plot/axis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lt::plot {

AngleAxis angle_axis(const std::vector<double>& angles_deg) {
    AngleAxis a;
    if (angles_deg.empty()) return a;
    a.unwrapped_deg.resize(angles_deg.size());
    a.unwrapped_deg[0] = angles_deg[0];
    for (std::size_t i = 1; i < angles_deg.size(); ++i) {
        double step = std::remainder(angles_deg[i] - angles_deg[i - 1], 360.0);  // [−180, 180]
        if (step == -180.0) step = 180.0;
        if (!std::isfinite(step)) step = 0.0;  // a non-finite angle: hold the last place
        a.unwrapped_deg[i] = a.unwrapped_deg[i - 1] + step;
    }
    const auto [lo, hi] = std::minmax_element(a.unwrapped_deg.begin(), a.unwrapped_deg.end());
    a.direction = a.unwrapped_deg.back() < a.unwrapped_deg.front() ? -1 : +1;
    double from = *lo, to = *hi;
    if (!(to > from)) to = from + 1.0;
    a.start_deg = a.direction > 0 ? from : to;
    a.end_deg = a.direction > 0 ? to : from;
    return a;
}

std::vector<bool> segment_breaks(const std::vector<double>& x, const std::vector<double>& y, const std::vector<int>& frame,
                                 double max_dx) {
    const std::size_t n = std::min(x.size(), y.size());
    std::vector<bool> b(n, true);
    for (std::size_t i = 1; i < n; ++i) {
        const bool finite = std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(x[i - 1]) && std::isfinite(y[i - 1]);
        const bool neighbours = frame.size() < n || frame[i] == frame[i - 1] + 1;
        b[i] = !finite || !neighbours || !(std::abs(x[i] - x[i - 1]) <= max_dx);
    }
    return b;
}

std::vector<Run> segment_runs(const std::vector<double>& x, const std::vector<double>& y, const std::vector<int>& frame,
                              double max_dx) {
    const std::vector<bool> b = segment_breaks(x, y, frame, max_dx);
    std::vector<Run> runs;
    for (std::size_t i = 0; i < b.size(); ++i) {
        if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
        if (b[i] || runs.empty()) runs.push_back(Run{i, i + 1});
        else runs.back().end = i + 1;
    }
    return runs;
}

std::size_t nearest_index(const std::vector<double>& values, double v) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < values.size(); ++i)
        if (std::abs(values[i] - v) < std::abs(values[best] - v)) best = i;
    return best;
}

std::vector<double> nice_ticks(double a, double b, int target, double* step_out) {
    std::vector<double> t;
    const double lo = std::min(a, b), hi = std::max(a, b);
    if (!std::isfinite(lo) || !std::isfinite(hi) || target < 1) return t;
    if (!(hi > lo)) {
        t.push_back(lo);
        if (step_out) *step_out = 1.0;
        return t;
    }
    const double raw = (hi - lo) / target, mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = 10.0 * mag;
    for (double m : {1.0, 2.0, 5.0})
        if (m * mag >= raw) {
            step = m * mag;
            break;
        }
    for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) t.push_back(k * step == 0.0 ? 0.0 : k * step);
    if (step_out) *step_out = step;
    return t;
}

std::string tick_label(double value, double step) {
    int decimals = 0;
    while (decimals < 6 && std::abs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-6)
        ++decimals;
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(value) < 0.5 * step * 1e-6 ? 0.0 : value);
    return buf;
}

Range finite_range(const std::vector<const std::vector<double>*>& lists, double pad_fraction, double min_pad) {
    double lo = INFINITY, hi = -INFINITY;
    for (const auto* l : lists)
        for (double v : *l)
            if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!(hi >= lo)) return Range{};
    const double pad = std::max(min_pad, pad_fraction * (hi - lo));
    return Range{lo - pad, hi + pad};
}

}  // namespace lt::plot
