// Tumour intensification (paper IV.C): make the found CBCT subregion and the tumour-free DRR
// window comparable, then subtract, so what is left is mostly the tumour.
#pragma once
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
