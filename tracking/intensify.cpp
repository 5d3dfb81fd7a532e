#include "tracking/intensify.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/errors.h"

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
    if (drr.width != proj.width || drr.height != proj.height)
        throw std::invalid_argument("fit_intensity: image sizes differ");
    auto used = [&](int x, int y) {
        return exclude.empty() || x < exclude.x || y < exclude.y || x >= exclude.x + exclude.w || y >= exclude.y + exclude.h;
    };
    double n = 0.0, md = 0.0, mp = 0.0;
    for (int y = 0; y < drr.height; ++y)
        for (int x = 0; x < drr.width; ++x)
            if (used(x, y)) {
                n += 1.0;
                md += drr.at(x, y);
                mp += proj.at(x, y);
            }
    IntensityFit f;
    if (n < 3.0) return f;
    md /= n;
    mp /= n;
    double sdd = 0.0, sdp = 0.0;
    for (int y = 0; y < drr.height; ++y)
        for (int x = 0; x < drr.width; ++x)
            if (used(x, y)) {
                const double d = drr.at(x, y) - md;
                sdd += d * d;
                sdp += d * (proj.at(x, y) - mp);
            }
    f.b = mp;
    if (!(sdd > 1e-14 * n * std::max(1.0, md * md))) return f;  // flat DRR: only the offset is known
    f.a = sdp / sdd;
    f.b = mp - f.a * md;
    f.ok = true;
    return f;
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

IntensityModel fit_intensity_model(const ImageF& drr, const ImageF& proj, const RectI& exclude) {
    if (drr.width != proj.width || drr.height != proj.height)
        throw std::invalid_argument("fit_intensity_model: image sizes differ");
    IntensityModel m;
    m.cx = 0.5 * (drr.width - 1);
    m.cy = 0.5 * (drr.height - 1);
    // The DRR is standardised first so the normal equations stay well conditioned.
    double n = 0.0, mean = 0.0, sq = 0.0;
    auto used = [&](int x, int y) {
        return exclude.empty() || x < exclude.x || y < exclude.y || x >= exclude.x + exclude.w || y >= exclude.y + exclude.h;
    };
    for (int y = 0; y < drr.height; ++y)
        for (int x = 0; x < drr.width; ++x)
            if (used(x, y)) {
                n += 1.0;
                mean += drr.at(x, y);
            }
    if (n < 8.0) return m;
    mean /= n;
    for (int y = 0; y < drr.height; ++y)
        for (int x = 0; x < drr.width; ++x)
            if (used(x, y)) sq += (drr.at(x, y) - mean) * (drr.at(x, y) - mean);
    const double sd = std::sqrt(sq / n);
    if (!(sd > 1e-12 * std::max(1.0, std::abs(mean)))) return m;
    double A[5][5] = {}, B[5] = {};
    for (int y = 0; y < drr.height; ++y)
        for (int x = 0; x < drr.width; ++x) {
            if (!used(x, y)) continue;
            const double t = (drr.at(x, y) - mean) / sd;
            const double f[5] = {1.0, t, t * t, (x - m.cx) / drr.width, (y - m.cy) / drr.height};
            for (int i = 0; i < 5; ++i) {
                B[i] += f[i] * proj.at(x, y);
                for (int j = 0; j < 5; ++j) A[i][j] += f[i] * f[j];
            }
        }
    // Gaussian elimination with partial pivoting.
    int piv[5] = {0, 1, 2, 3, 4};
    for (int col = 0; col < 5; ++col) {
        int best = col;
        for (int r = col + 1; r < 5; ++r)
            if (std::abs(A[r][col]) > std::abs(A[best][col])) best = r;
        if (!(std::abs(A[best][col]) > 1e-12 * n)) return m;
        std::swap(A[col], A[best]);
        std::swap(B[col], B[best]);
        std::swap(piv[col], piv[best]);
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
    m.c[2] = k[2] / (sd * sd);
    m.c[1] = k[1] / sd - 2.0 * k[2] * mean / (sd * sd);
    m.c[0] = k[0] - k[1] * mean / sd + k[2] * mean * mean / (sd * sd);
    m.c[3] = k[3] / drr.width;
    m.c[4] = k[4] / drr.height;
    m.ok = true;
    return m;
}

namespace {
ImageF subtract_fitted(const ImageF& proj, const ImageF& drr, const RectI& exclude) {
    ImageF out(proj.width, proj.height);
    const IntensityModel m = fit_intensity_model(drr, proj, exclude);
    if (m.ok) {
        for (int y = 0; y < proj.height; ++y)
            for (int x = 0; x < proj.width; ++x) out.at(x, y) = float(proj.at(x, y) - m(drr.at(x, y), x, y));
        return out;
    }
    const IntensityFit f = fit_intensity(drr, proj, exclude);
    for (std::size_t i = 0; i < out.px.size(); ++i) out.px[i] = float(proj.px[i] - (f.a * drr.px[i] + f.b));
    return out;
}
}  // namespace

ImageF intensify(const ImageF& proj, const ImageF& drr, Intensification variant, const RectI& exclude) {
    if (drr.width != proj.width || drr.height != proj.height)
        throw std::invalid_argument("intensify: image sizes differ");
    switch (variant) {
        case Intensification::HisteqSubtract: {
            const ImageF hp = histogram_equalize(proj), hd = histogram_equalize(drr);
            ImageF out(proj.width, proj.height);
            for (std::size_t i = 0; i < out.px.size(); ++i) out.px[i] = hp.px[i] - hd.px[i];
            return out;
        }
        case Intensification::FitSubtract: return subtract_fitted(proj, drr, exclude);
        case Intensification::FitHisteq: return subtract_fitted(histogram_equalize(proj), histogram_equalize(drr), exclude);
    }
    return {};
}

}  // namespace lt
