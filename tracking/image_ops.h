// The small image operations the tracker composes, on the CPU: the reference for the GL
// backend's passes (tracking/gl_image_ops.h), which must give the same numbers. The reductions
// return sums in double; what they mean (structure score, Gauss-Newton step) is decided once,
// in tracker.cpp.
#pragma once
#include "core/image.h"
#include "tracking/intensify.h"

namespace lt {

// Bilinear samples at (x0 + i, y0 + j), i < w, j < h; outside the image the edge pixel repeats.
// Integer x0, y0 give an exact copy (a crop).
ImageF crop_bilinear(const ImageF& img, double x0, double y0, int w, int h);

// 2x2 box average (odd last row / column dropped).
ImageF downsample2(const ImageF& img);

// sum v, sum v·x, sum v·y over the image (x, y in pixels): an intensity-weighted centroid.
struct CentroidSums {
    double sum = 0.0, sx = 0.0, sy = 0.0;
};
CentroidSums centroid_sums(const ImageF& img);

// Mean structure tensor terms of forward differences inside `r` (image pixels, clipped):
// sums of gx², gx·gy, gy² over the n pixels whose right and lower neighbours lie in r.
struct StructureSums {
    double sxx = 0.0, sxy = 0.0, syy = 0.0, n = 0.0;
};
StructureSums structure_sums(const ImageF& img, const RectI& r);

// Gauss-Newton terms for aligning a projection to a DRR under an intensity model: `big` is the
// projection resampled one pixel beyond the DRR on every side ((w + 2) x (h + 2)); with
// sub = big's interior, r = sub - m(drr) and central-difference gradients g of big, the sums
// of gx², gx·gy, gy², gx·r, gy·r outside `exclude` (DRR pixels).
struct AlignmentSums {
    double hxx = 0.0, hxy = 0.0, hyy = 0.0, bx = 0.0, by = 0.0;
};
AlignmentSums alignment_sums(const ImageF& big, const ImageF& drr, const IntensityModel& m, const RectI& exclude);

}  // namespace lt
