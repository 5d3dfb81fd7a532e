// Tumour intensification (paper IV.C): make the found CBCT subregion and the tumour-free DRR
// window comparable, then subtract, so what is left is mostly the tumour.
#pragma once
#include <algorithm>
#include <cmath>
#include <string>

#include "core/image.h"

namespace lt {

// Rank-based histogram equalisation of a float image (not 8-bit): each pixel becomes
// (rank + 0.5) / n in (0, 1), ties sharing their mean rank. Monotone, so it removes any
// increasing intensity mapping between modalities.
ImageF histogram_equalize(const ImageF& img);

// Least-squares a·drr + b ≈ proj over the image, optionally leaving out `exclude` (the
// tumour box, which the tumour-free DRR lacks). ok is false when the DRR is flat there.
struct IntensityFit {
    double a = 0.0, b = 0.0;
    bool ok = false;
};
IntensityFit fit_intensity(const ImageF& drr, const ImageF& proj, const RectI& exclude = {});

// Least-squares proj ≈ c0 + c1·d + c2·d² + c3·x + c4·y (x, y in window pixels, centred):
// the quadratic term absorbs scatter / beam-hardening compression of the X-ray's line
// integrals, the plane a smooth scatter background. ok is false when the system is singular.
struct IntensityModel {
    double c[5] = {0, 0, 0, 0, 0};
    double cx = 0.0, cy = 0.0;  // window centre used for x, y
    bool ok = false;
    double operator()(double d, int x, int y) const {
        return c[0] + c[1] * d + c[2] * d * d + c[3] * (x - cx) + c[4] * (y - cy);
    }
};
IntensityModel fit_intensity_model(const ImageF& drr, const ImageF& proj, const RectI& exclude = {});

// What both fits need, in one pass set (a backend computes it where the images are): the count,
// mean and standard deviation of the DRR outside `exclude`, then the normal equations of
// proj ≈ Σ k_i f_i with f = (1, t, t², (x - cx)/w, (y - cy)/h), t = (drr - mean) / sd.
// flat: the DRR has no variance there (A is then not filled; B[0] still sums proj).
struct IntensitySums {
    int width = 0, height = 0;
    double n = 0.0, mean = 0.0, sd = 0.0;
    bool flat = true;
    double A[5][5] = {}, B[5] = {};
};
IntensitySums intensity_sums(const ImageF& drr, const ImageF& proj, const RectI& exclude = {});
// The same sums over any pixel source: drr(x, y), proj(x, y) the values and used(x, y) whether
// pixel (x, y) of a width x height grid counts. For a reference that is not an image, e.g. the
// breathing reference's shifted one, which leaves out pixels it would read from outside.
template <class Drr, class Proj, class Used>
IntensitySums intensity_sums_of(int width, int height, const Drr& drr, const Proj& proj, const Used& used) {
    IntensitySums s;
    s.width = width;
    s.height = height;
    double mean = 0.0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            if (used(x, y)) {
                s.n += 1.0;
                mean += drr(x, y);
                s.B[0] += proj(x, y);
            }
    if (!(s.n > 0.0)) return s;
    s.mean = mean / s.n;
    double sq = 0.0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            if (used(x, y)) sq += (drr(x, y) - s.mean) * (drr(x, y) - s.mean);
    s.sd = std::sqrt(sq / s.n);
    // The DRR is standardised so the normal equations stay well conditioned.
    s.flat = !(s.sd > 1e-12 * std::max(1.0, std::abs(s.mean)));
    if (s.flat) return s;
    s.B[0] = 0.0;
    const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            if (!used(x, y)) continue;
            const double t = (drr(x, y) - s.mean) / s.sd, p = proj(x, y);
            const double f[5] = {1.0, t, t * t, (x - cx) / width, (y - cy) / height};
            for (int i = 0; i < 5; ++i) {
                s.B[i] += f[i] * p;
                for (int j = i; j < 5; ++j) s.A[i][j] += f[i] * f[j];
            }
        }
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < i; ++j) s.A[i][j] = s.A[j][i];
    return s;
}
// The quadratic + plane model from the sums (ok false when too few pixels, flat or singular).
IntensityModel solve_intensity_model(const IntensitySums& s);
// The linear fit a·drr + b from the same sums (its 2x2 block); a flat DRR gives a = 0, b = mean proj.
IntensityFit solve_intensity_fit(const IntensitySums& s);
// proj - m(drr, x, y) per pixel (in double, stored as float).
ImageF subtract_model(const ImageF& proj, const ImageF& drr, const IntensityModel& m);
// The model a·d + b (what the linear fit subtracts).
IntensityModel linear_model(double a, double b);

enum class Intensification {
    HisteqSubtract,  // the paper: histeq(proj) - histeq(drr)
    FitSubtract,     // proj - model(drr), the model of fit_intensity_model (linear when singular)
    FitHisteq,       // histeq(proj) - (a·histeq(drr) + b): equalised, then fitted
};
Intensification parse_intensification(const std::string& name);  // UsageError when unknown
std::string to_string(Intensification v);

// proj and drr have the same size (the matching window); the result too. `exclude` is
// left out of the fits. The steps are those of the backend form (tracking/backend.h), run on the CPU.
ImageF intensify(const ImageF& proj, const ImageF& drr, Intensification variant, const RectI& exclude = {});

}  // namespace lt
