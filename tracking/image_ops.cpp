#include "tracking/image_ops.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lt {

ImageF crop_bilinear(const ImageF& img, double x0, double y0, int w, int h) {
    if (img.empty() || w < 0 || h < 0) throw std::invalid_argument("crop_bilinear: empty source or negative size");
    ImageF out(w, h);
    const int fx = int(std::floor(x0)), fy = int(std::floor(y0));
    const double ax = x0 - fx, ay = y0 - fy;
    auto px = [&](int x, int y) {
        x = std::clamp(x, 0, img.width - 1);
        y = std::clamp(y, 0, img.height - 1);
        return double(img.at(x, y));
    };
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const int x = fx + i, y = fy + j;
            const double top = (1 - ax) * px(x, y) + ax * px(x + 1, y);
            const double bot = (1 - ax) * px(x, y + 1) + ax * px(x + 1, y + 1);
            out.at(i, j) = float((1 - ay) * top + ay * bot);
        }
    return out;
}

ImageF downsample2(const ImageF& img) {
    ImageF out(img.width / 2, img.height / 2);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            out.at(x, y) = 0.25f * (img.at(2 * x, 2 * y) + img.at(2 * x + 1, 2 * y) + img.at(2 * x, 2 * y + 1) +
                                    img.at(2 * x + 1, 2 * y + 1));
    return out;
}

CentroidSums centroid_sums(const ImageF& img) {
    CentroidSums s;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const double v = img.at(x, y);
            s.sum += v;
            s.sx += v * x;
            s.sy += v * y;
        }
    return s;
}

StructureSums structure_sums(const ImageF& img, const RectI& r) {
    const RectI q = r.intersect(RectI{0, 0, img.width, img.height});
    StructureSums s;
    for (int y = q.y; y + 1 < q.y + q.h; ++y)
        for (int x = q.x; x + 1 < q.x + q.w; ++x) {
            const double v = img.at(x, y);
            const double gx = img.at(x + 1, y) - v;
            const double gy = img.at(x, y + 1) - v;
            s.sxx += gx * gx;
            s.sxy += gx * gy;
            s.syy += gy * gy;
            s.n += 1.0;
        }
    return s;
}

AlignmentSums alignment_sums(const ImageF& big, const ImageF& drr, const IntensityModel& m, const RectI& exclude) {
    if (big.width != drr.width + 2 || big.height != drr.height + 2)
        throw std::invalid_argument("alignment_sums: the resampled projection must be the DRR plus one pixel around");
    AlignmentSums a;
    for (int y = 0; y < drr.height; ++y)
        for (int x = 0; x < drr.width; ++x) {
            if (exclude.contains_point(x, y)) continue;
            const double r = big.at(x + 1, y + 1) - m(drr.at(x, y), x, y);
            const double gx = 0.5 * (big.at(x + 2, y + 1) - big.at(x, y + 1));
            const double gy = 0.5 * (big.at(x + 1, y + 2) - big.at(x + 1, y));
            a.hxx += gx * gx;
            a.hxy += gx * gy;
            a.hyy += gy * gy;
            a.bx += gx * r;
            a.by += gy * r;
        }
    return a;
}

}  // namespace lt
