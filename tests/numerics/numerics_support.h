// Helpers of the numerical-extremes tests: an independent double-precision NCC (two-pass,
// no summed-area tables), textured images, the one headless GL context, and a count of the
// heap bytes this process holds (global operator new is replaced in alloc_probe.cpp).
#pragma once
#include <cstddef>

#include "core/image.h"

namespace lt {
class GlContext;
}

namespace lt::numerics {

// NCC of templ at top-left (x, y) of target by two-pass double sums; NaN when either side
// has exactly zero variance (no correlation defined).
double ncc_double(const ImageF& target, const ImageF& templ, int x, int y);

// offset + amplitude * (smooth pattern + a little noise), zero-mean pattern of unit scale.
ImageF textured(int w, int h, double offset, double amplitude, unsigned seed);
ImageF crop(const ImageF& img, int x0, int y0, int w, int h);

GlContext& gl();  // created on first use; throws GlError when none (the tests then fail)

// Heap bytes obtained through operator new and not yet freed, and the peak since the reset.
std::size_t heap_live_bytes();
std::size_t heap_peak_bytes();
void heap_reset_peak();

}  // namespace lt::numerics
