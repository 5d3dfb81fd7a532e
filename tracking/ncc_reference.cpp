// The direct two-pass NCC at one position, the sub-pixel peak fit and the peak search of
// tracking/ncc.h: what needs no OpenCV (the GPU check links these without the map's FFT path).
#include <algorithm>
#include <cmath>

#include "tracking/ncc.h"

namespace lt {

double ncc_reference(const ImageF& target, const ImageF& templ, int x, int y, bool* flat) {
    const int tw = templ.width, th = templ.height;
    const double n = double(tw) * double(th);
    double fm = 0.0, wm = 0.0;
    for (int t = 0; t < th; ++t)
        for (int u = 0; u < tw; ++u) {
            fm += templ.at(u, t);
            wm += target.at(x + u, y + t);
        }
    fm /= n;
    wm /= n;
    double sfw = 0.0, sff = 0.0, sww = 0.0;
    for (int t = 0; t < th; ++t)
        for (int u = 0; u < tw; ++u) {
            const double f = double(templ.at(u, t)) - fm, w = double(target.at(x + u, y + t)) - wm;
            sfw += f * w;
            sff += f * f;
            sww += w * w;
        }
    const bool is_flat_pair = ncc_is_flat(sff, n, fm) || ncc_is_flat(sww, n, wm);
    if (flat) *flat = is_flat_pair;
    if (is_flat_pair) return 0.0;
    return std::clamp(sfw / std::sqrt(sff * sww), -1.0, 1.0);
}

glm::dvec2 subpixel_offset(const NccMap& map, int bx, int by) {
    auto usable = [&](int x, int y) { return x >= 0 && y >= 0 && x < map.width && y < map.height && !map.is_flat(x, y); };
    const double c0 = map.at(bx, by);
    bool full = true;
    for (int j = -1; j <= 1; ++j)
        for (int i = -1; i <= 1; ++i) full = full && usable(bx + i, by + j);
    if (full) {
        // Least-squares f = a + b x + c y + d x^2 + e x y + g y^2 over the 3x3: the cross term
        // keeps tilted (oriented-structure) peaks from biasing the vertex.
        double sx = 0, sy = 0, sxy = 0, col_side = 0, col_mid = 0, row_side = 0, row_mid = 0;
        for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
                const double v = map.at(bx + i, by + j);
                sx += i * v;
                sy += j * v;
                sxy += i * j * v;
                (i ? col_side : col_mid) += v;
                (j ? row_side : row_mid) += v;
            }
        const double b = sx / 6.0, c = sy / 6.0, e = sxy / 4.0;
        const double d = col_side / 6.0 - col_mid / 3.0, g = row_side / 6.0 - row_mid / 3.0;
        const double det = 4.0 * d * g - e * e;
        if (d < 0.0 && det > 0.0) {
            const glm::dvec2 v(-(2.0 * g * b - e * c) / det, -(2.0 * d * c - e * b) / det);
            if (std::abs(v.x) <= 1.0 && std::abs(v.y) <= 1.0) return v;
        }
    }
    // Fallback: separable parabolas through the peak and its neighbours on each axis.
    auto vertex = [](double l, double c, double r) {
        const double d = l - 2.0 * c + r;
        if (!(d < 0.0)) return 0.0;
        return std::clamp(0.5 * (l - r) / d, -0.5, 0.5);
    };
    glm::dvec2 v(0.0);
    if (usable(bx - 1, by) && usable(bx + 1, by)) v.x = vertex(map.at(bx - 1, by), c0, map.at(bx + 1, by));
    if (usable(bx, by - 1) && usable(bx, by + 1)) v.y = vertex(map.at(bx, by - 1), c0, map.at(bx, by + 1));
    return v;
}

NccPeak find_peak(const NccMap& map, double exclusion_px) {
    NccPeak p;
    p.flat_template = map.flat_template;
    p.second_cc = -1.0;
    if (map.empty() || map.flat_template) return p;
    int bx = -1, by = -1;
    double best = -2.0;
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x)
            if (!map.is_flat(x, y) && map.at(x, y) > best) {
                best = map.at(x, y);
                bx = x;
                by = y;
            }
    if (bx < 0) return p;
    p.valid = true;
    p.x = map.origin_x + bx;
    p.y = map.origin_y + by;
    p.cc = best;

    p.subpixel = glm::dvec2(p.x, p.y) + subpixel_offset(map, bx, by);

    // Ambiguity: best local maximum outside the exclusion radius.
    const double ex2 = exclusion_px * exclusion_px;
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x) {
            if (map.is_flat(x, y)) continue;
            const double v = map.at(x, y);
            if (v <= p.second_cc) continue;
            const double ddx = x - bx, ddy = y - by;
            if (ddx * ddx + ddy * ddy <= ex2) continue;
            bool local_max = true;
            auto usable = [&](int x, int y) {
                return x >= 0 && y >= 0 && x < map.width && y < map.height && !map.is_flat(x, y);
            };
            for (int j = -1; j <= 1 && local_max; ++j)
                for (int i = -1; i <= 1; ++i)
                    if ((i || j) && usable(x + i, y + j) && map.at(x + i, y + j) > v) {
                        local_max = false;
                        break;
                    }
            if (local_max) {
                p.second_cc = v;
                p.second_x = map.origin_x + x;
                p.second_y = map.origin_y + y;
            }
        }
    return p;
}

}  // namespace lt
