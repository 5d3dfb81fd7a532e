#include "tracking/intensify.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/errors.h"
#include "tracking/backend.h"

namespace lt {

ImageF histogram_equalize(const ImageF& img) {
    ImageF out(img.width, img.height);
    const std::size_t n = img.px.size();
    if (n == 0) return out;
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return img.px[a] < img.px[b]; });
    for (std::size_t i = 0; i < n;) {
        std::size_t j = i;
        while (j + 1 < n && img.px[order[j + 1]] == img.px[order[i]]) ++j;
        const double rank = 0.5 * double(i + j);  // ties share their mean rank
        const float v = float((rank + 0.5) / double(n));
        for (std::size_t k = i; k <= j; ++k) out.px[order[k]] = v;
        i = j + 1;
    }
    return out;
}

IntensityFit fit_intensity(const ImageF& drr, const ImageF& proj, const RectI& exclude) {
    return solve_intensity_fit(intensity_sums(drr, proj, exclude));
}

Intensification parse_intensification(const std::string& name) {
    if (name == "histeq-subtract") return Intensification::HisteqSubtract;
    if (name == "fit-subtract") return Intensification::FitSubtract;
    if (name == "fit-histeq") return Intensification::FitHisteq;
    throw UsageError("unknown intensification '" + name + "' (histeq-subtract, fit-subtract, fit-histeq)");
}

std::string to_string(Intensification v) {
    switch (v) {
        case Intensification::HisteqSubtract: return "histeq-subtract";
        case Intensification::FitSubtract: return "fit-subtract";
        case Intensification::FitHisteq: return "fit-histeq";
    }
    return "?";
}

IntensitySums intensity_sums(const ImageF& drr, const ImageF& proj, const RectI& exclude) {
    if (drr.width != proj.width || drr.height != proj.height)
        throw std::invalid_argument("intensity_sums: image sizes differ");
    return intensity_sums_of(
        drr.width, drr.height, [&](int x, int y) { return double(drr.at(x, y)); },
        [&](int x, int y) { return double(proj.at(x, y)); }, [&](int x, int y) { return !exclude.contains_point(x, y); });
}

IntensityModel solve_intensity_model(const IntensitySums& s) {
    IntensityModel m;
    m.cx = 0.5 * (s.width - 1);
    m.cy = 0.5 * (s.height - 1);
    if (s.n < 8.0 || s.flat) return m;
    double A[5][5], B[5];
    for (int i = 0; i < 5; ++i) {
        B[i] = s.B[i];
        for (int j = 0; j < 5; ++j) A[i][j] = s.A[i][j];
    }
    // Gaussian elimination with partial pivoting.
    for (int col = 0; col < 5; ++col) {
        int best = col;
        for (int r = col + 1; r < 5; ++r)
            if (std::abs(A[r][col]) > std::abs(A[best][col])) best = r;
        if (!(std::abs(A[best][col]) > 1e-12 * s.n)) return m;
        std::swap(A[col], A[best]);
        std::swap(B[col], B[best]);
        for (int r = col + 1; r < 5; ++r) {
            const double f = A[r][col] / A[col][col];
            for (int j = col; j < 5; ++j) A[r][j] -= f * A[col][j];
            B[r] -= f * B[col];
        }
    }
    double k[5];
    for (int i = 4; i >= 0; --i) {
        double v = B[i];
        for (int j = i + 1; j < 5; ++j) v -= A[i][j] * k[j];
        k[i] = v / A[i][i];
    }
    // Back to the DRR's own units: t = (d - mean) / sd.
    const double mean = s.mean, sd = s.sd;
    m.c[2] = k[2] / (sd * sd);
    m.c[1] = k[1] / sd - 2.0 * k[2] * mean / (sd * sd);
    m.c[0] = k[0] - k[1] * mean / sd + k[2] * mean * mean / (sd * sd);
    m.c[3] = k[3] / s.width;
    m.c[4] = k[4] / s.height;
    m.ok = true;
    return m;
}

IntensityFit solve_intensity_fit(const IntensitySums& s) {
    IntensityFit f;
    if (s.n < 3.0) return f;
    f.b = s.B[0] / s.n;
    if (s.flat) return f;  // only the offset is known
    // proj ≈ k0 + k1·t on the (1, t) block; t = (d - mean) / sd.
    const double det = s.n * s.A[1][1] - s.A[0][1] * s.A[0][1];
    if (!(det > 1e-12 * s.n * s.n)) return f;
    const double k1 = (s.n * s.B[1] - s.A[0][1] * s.B[0]) / det;
    const double k0 = (s.B[0] - k1 * s.A[0][1]) / s.n;
    f.a = k1 / s.sd;
    f.b = k0 - k1 * s.mean / s.sd;
    f.ok = true;
    return f;
}

IntensityModel fit_intensity_model(const ImageF& drr, const ImageF& proj, const RectI& exclude) {
    return solve_intensity_model(intensity_sums(drr, proj, exclude));
}

IntensityModel linear_model(double a, double b) {
    IntensityModel m;
    m.c[0] = b;
    m.c[1] = a;
    m.ok = true;
    return m;
}

ImageF subtract_model(const ImageF& proj, const ImageF& drr, const IntensityModel& m) {
    if (drr.width != proj.width || drr.height != proj.height)
        throw std::invalid_argument("subtract_model: image sizes differ");
    ImageF out(proj.width, proj.height);
    for (int y = 0; y < proj.height; ++y)
        for (int x = 0; x < proj.width; ++x) out.at(x, y) = float(proj.at(x, y) - m(drr.at(x, y), x, y));
    return out;
}

namespace {
// The fitted model, or the linear fit where the quadratic is singular.
IntensityModel model_or_linear(const IntensitySums& s) {
    const IntensityModel m = solve_intensity_model(s);
    if (m.ok) return m;
    const IntensityFit f = solve_intensity_fit(s);
    return linear_model(f.a, f.b);
}
}  // namespace

BackendImage intensify(ComputeBackend& backend, const BackendImage& proj, const BackendImage& drr,
                       Intensification variant, const RectI& exclude) {
    if (drr.width != proj.width || drr.height != proj.height)
        throw std::invalid_argument("intensify: image sizes differ");
    switch (variant) {
        case Intensification::HisteqSubtract:
            return backend.subtract_model(backend.histogram_equalize(proj), backend.histogram_equalize(drr),
                                          linear_model(1.0, 0.0));
        case Intensification::FitSubtract:
            return backend.subtract_model(proj, drr, model_or_linear(backend.intensity_sums(drr, proj, exclude)));
        case Intensification::FitHisteq: {
            const BackendImage hp = backend.histogram_equalize(proj), hd = backend.histogram_equalize(drr);
            return backend.subtract_model(hp, hd, model_or_linear(backend.intensity_sums(hd, hp, exclude)));
        }
    }
    return {};
}

}  // namespace lt
