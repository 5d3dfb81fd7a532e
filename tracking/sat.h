// Summed-area tables (paper, section V) in double precision, on data shifted by its own
// mean so that windows of a 60000-offset image keep their tiny variance.
#pragma once
#include <cstddef>
#include <vector>

namespace lt {

class SummedAreaTable {
public:
    SummedAreaTable() = default;
    // `values` is width x height, row-major. shift_value is subtracted before summing.
    SummedAreaTable(const double* values, int width, int height, double shift_value);

    int width() const { return width_; }
    int height() const { return height_; }
    double shift() const { return shift_; }
    // Sums of (v - shift) and (v - shift)^2 over the w x h window at top-left (x, y).
    double sum(int x, int y, int w, int h) const { return box(s1_, x, y, w, h); }
    double sum_sq(int x, int y, int w, int h) const { return box(s2_, x, y, w, h); }
    double total_sq() const { return s2_.empty() ? 0.0 : s2_.back(); }

private:
    double box(const std::vector<double>& t, int x, int y, int w, int h) const {
        const std::size_t W = std::size_t(width_) + 1;
        return t[(y + h) * W + (x + w)] - t[y * W + (x + w)] - t[(y + h) * W + x] + t[y * W + x];
    }
    int width_ = 0, height_ = 0;
    double shift_ = 0.0;
    std::vector<double> s1_, s2_;  // (width+1) x (height+1), first row and column zero
};

}  // namespace lt
