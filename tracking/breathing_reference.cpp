#include "tracking/breathing_reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/parallel.h"
#include "tracking/image_ops.h"
#include "tracking/intensify.h"

namespace lt {
namespace {

// Bilinear sample with its gradient; false outside the image's pixel centres.
bool sample(const ImageF& img, double x, double y, double& v, glm::dvec2& g) {
    if (!(x >= 0.0 && y >= 0.0 && x <= img.width - 1.0 && y <= img.height - 1.0)) return false;
    const int x0 = std::min(int(x), img.width - 2 < 0 ? 0 : img.width - 2);
    const int y0 = std::min(int(y), img.height - 2 < 0 ? 0 : img.height - 2);
    const int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
    const double fx = x - x0, fy = y - y0;
    const double a = img.at(x0, y0), b = img.at(x1, y0), c = img.at(x0, y1), d = img.at(x1, y1);
    v = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
    g = glm::dvec2((1 - fy) * (b - a) + fy * (d - c), (1 - fx) * (c - a) + fx * (d - b));
    return true;
}

// One displacement's fit over the region: the reference's values and soft gradients there,
// the intensity model, its residuals. Region-local pixel coordinates for the model.
struct Fit {
    IntensityModel model;
    double cost = 0.0;
    double hxx = 0.0, hxy = 0.0, hyy = 0.0, bx = 0.0, by = 0.0;  // Gauss-Newton normal equations
    bool ok = false;
};

Fit fit_at(const ImageF& proj, const ImageF& still, const ImageF& soft, const RectI& region, const RectI& exclude,
           glm::dvec2 d) {
    const int n = region.w * region.h;
    std::vector<double> ref(std::size_t(n), 0.0);
    std::vector<glm::dvec2> grad(std::size_t(n), glm::dvec2(0.0));
    std::vector<char> used(std::size_t(n), 0);
    for (int y = 0; y < region.h; ++y)
        for (int x = 0; x < region.w; ++x) {
            const int px = region.x + x, py = region.y + y;
            if (exclude.contains_point(px, py)) continue;
            double v;
            glm::dvec2 g;
            // Read as breathing_reference reads it, clamped to the border (no slope across it): every
            // displacement's cost is over the same pixels, so costs compare. Leaving out the pixels a
            // shift moves past the border favoured large shifts that dropped the worst-fitting ones.
            const double sx = px - d.x, sy = py - d.y;
            const double cx = std::clamp(sx, 0.0, soft.width - 1.0), cy = std::clamp(sy, 0.0, soft.height - 1.0);
            sample(soft, cx, cy, v, g);
            if (cx != sx) g.x = 0.0;
            if (cy != sy) g.y = 0.0;
            const std::size_t i = std::size_t(y) * region.w + x;
            ref[i] = still.at(px, py) + v;
            grad[i] = g;
            used[i] = 1;
        }
    // The model's sums over the used pixels (intensify.h's standardised quadratic + plane).
    const auto at = [&](int x, int y) { return std::size_t(y) * region.w + x; };
    const IntensitySums s = intensity_sums_of(
        region.w, region.h, [&](int x, int y) { return ref[at(x, y)]; },
        [&](int x, int y) { return double(proj.at(region.x + x, region.y + y)); }, [&](int x, int y) { return used[at(x, y)] != 0; });
    Fit f;
    if (!(s.n >= 16.0) || s.flat) return f;
    f.model = solve_intensity_model(s);
    if (!f.model.ok) return f;
    // e(d + D) ~ e + m'(ref) g.D, since the soft part is read at x - d.
    double cost = 0.0;
    for (int y = 0; y < region.h; ++y)
        for (int x = 0; x < region.w; ++x) {
            const std::size_t i = std::size_t(y) * region.w + x;
            if (!used[i]) continue;
            const double e = proj.at(region.x + x, region.y + y) - f.model(ref[i], x, y);
            const glm::dvec2 j = (f.model.c[1] + 2.0 * f.model.c[2] * ref[i]) * grad[i];
            cost += e * e;
            f.hxx += j.x * j.x;
            f.hxy += j.x * j.y;
            f.hyy += j.y * j.y;
            f.bx += j.x * e;
            f.by += j.y * e;
        }
    f.cost = cost / s.n;
    f.ok = true;
    return f;
}

// Gauss-Newton from d (whose fit is f) until the step is small, the cost stops falling or the
// iterations run out; d and f end at the last accepted displacement.
void descend(const ImageF& proj, const ImageF& still, const ImageF& soft, const RectI& reg, const RectI& exclude,
             const BreathingShiftOptions& opts, glm::dvec2& d, Fit& f) {
    for (int it = 0; it < opts.iterations && f.ok; ++it) {
        const double det = f.hxx * f.hyy - f.hxy * f.hxy;
        if (!(det > 1e-12 * (f.hxx + f.hyy) * (f.hxx + f.hyy))) break;
        glm::dvec2 step(-(f.hyy * f.bx - f.hxy * f.by) / det, -(f.hxx * f.by - f.hxy * f.bx) / det);
        const double len = glm::length(step);
        if (len > 2.0) step *= 2.0 / len;  // trust region: two pixels per step
        // Halve the step until the cost goes down (at most three times).
        Fit next;
        glm::dvec2 nd = d;
        for (int h = 0; h < 4; ++h, step *= 0.5) {
            nd = d + step;
            if (glm::length(nd) > opts.max_shift_px) continue;
            next = fit_at(proj, still, soft, reg, exclude, nd);
            if (next.ok && next.cost < f.cost) break;
            next.ok = false;
        }
        if (!next.ok) break;
        d = nd;
        f = next;
        if (glm::length(step) < 0.02) break;
    }
}

}  // namespace

ImageF breathing_reference(const ImageF& still, const ImageF& soft, glm::dvec2 shift) {
    if (still.width != soft.width || still.height != soft.height)
        throw std::invalid_argument("breathing_reference: image sizes differ");
    ImageF out(still.width, still.height);
    for (int y = 0; y < still.height; ++y)
        for (int x = 0; x < still.width; ++x) {
            const double sx = std::clamp(x - shift.x, 0.0, still.width - 1.0);
            const double sy = std::clamp(y - shift.y, 0.0, still.height - 1.0);
            double v;
            glm::dvec2 g;
            sample(soft, sx, sy, v, g);
            out.at(x, y) = float(still.at(x, y) + v);
        }
    return out;
}

BreathingShift estimate_breathing_shift(const ImageF& proj, const ImageF& still, const ImageF& soft,
                                        const RectI& region, const RectI& exclude,
                                        const std::vector<glm::dvec2>& starts, const BreathingShiftOptions& opts) {
    if (proj.width != still.width || proj.height != still.height || soft.width != still.width || soft.height != still.height)
        throw std::invalid_argument("estimate_breathing_shift: image sizes differ");
    const RectI reg = region.intersect(RectI{0, 0, proj.width, proj.height});
    BreathingShift out;
    const Fit at_zero = fit_at(proj, still, soft, reg, exclude, glm::dvec2(0.0));
    if (!at_zero.ok) return out;
    out.ok = true;
    out.cost = out.cost_static = at_zero.cost;
    std::vector<glm::dvec2> from;
    if (opts.from_static) from.push_back(glm::dvec2(0.0));
    for (const glm::dvec2& s0 : starts)
        if (glm::length(s0) <= opts.max_shift_px) from.push_back(s0);
    // Each start's Gauss-Newton on a core of its own (the tracker's other core is idle here);
    // the lowest cost wins in the starts' order, whichever finished first.
    std::vector<glm::dvec2> at(from.size());
    std::vector<Fit> fits(from.size());
    parallel_for(int(from.size()), [&](int b, int e) {
        for (int i = b; i < e; ++i) {
            at[std::size_t(i)] = from[std::size_t(i)];
            fits[std::size_t(i)] = from[std::size_t(i)] == glm::dvec2(0.0) ? at_zero : fit_at(proj, still, soft, reg, exclude, from[std::size_t(i)]);
            descend(proj, still, soft, reg, exclude, opts, at[std::size_t(i)], fits[std::size_t(i)]);
        }
    }, 1);
    for (std::size_t i = 0; i < from.size(); ++i)
        if (fits[i].ok && fits[i].cost < out.cost) {
            out.cost = fits[i].cost;
            out.shift_px = at[i];
        }
    return out;
}

ImageF upsample2(const ImageF& coarse, double x0, double y0, int w, int h) {
    ImageF out(w, h);
    if (coarse.px.empty()) return out;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double v;
            glm::dvec2 g;
            sample(coarse, std::clamp(x0 + 0.5 * x, 0.0, coarse.width - 1.0), std::clamp(y0 + 0.5 * y, 0.0, coarse.height - 1.0), v, g);
            out.at(x, y) = float(v);
        }
    return out;
}

BreathingShift measure_breathing_shift(const ImageF& proj, const ImageF& still, const ImageF& soft,
                                       const RectI& region, const RectI& exclude,
                                       const std::vector<glm::dvec2>& starts, const BreathingShiftOptions& opts) {
    // Coarse pixel c covers fine pixels 2c, 2c + 1: rects halve (the exclusion grows to cover).
    const RectI creg{region.x / 2, region.y / 2, region.w / 2, region.h / 2};
    const RectI cex = exclude.empty() ? RectI{}
                                      : RectI{exclude.x / 2, exclude.y / 2, (exclude.x + exclude.w + 1) / 2 - exclude.x / 2,
                                              (exclude.y + exclude.h + 1) / 2 - exclude.y / 2};
    std::vector<glm::dvec2> cstarts;
    for (const glm::dvec2& s0 : starts) cstarts.push_back(0.5 * s0);
    BreathingShiftOptions co = opts;
    co.max_shift_px = 0.5 * opts.max_shift_px;
    co.iterations = 6;
    const BreathingShift coarse =
        estimate_breathing_shift(downsample2(proj), downsample2(still), downsample2(soft), creg, cex, cstarts, co);
    if (!coarse.ok) return coarse;
    BreathingShiftOptions fo = opts;
    fo.iterations = 2;
    fo.from_static = false;  // the static reference's cost is still measured: a displacement must earn its place
    BreathingShift fine = estimate_breathing_shift(proj, still, soft, region, exclude, {2.0 * coarse.shift_px}, fo);
    return fine;
}

}  // namespace lt
