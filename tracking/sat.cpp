#include "tracking/sat.h"

namespace lt {

SummedAreaTable::SummedAreaTable(const double* values, int width, int height, double shift_value)
    : width_(width), height_(height), shift_(shift_value) {
    const std::size_t W = std::size_t(width) + 1;
    s1_.assign(W * (std::size_t(height) + 1), 0.0);
    s2_.assign(s1_.size(), 0.0);
    for (int y = 0; y < height; ++y) {
        double row1 = 0.0, row2 = 0.0;
        const double* src = values + std::size_t(y) * std::size_t(width);
        for (int x = 0; x < width; ++x) {
            const double v = src[x] - shift_value;
            row1 += v;
            row2 += v * v;
            s1_[(y + 1) * W + x + 1] = s1_[y * W + x + 1] + row1;
            s2_[(y + 1) * W + x + 1] = s2_[y * W + x + 1] + row2;
        }
    }
}

}  // namespace lt
