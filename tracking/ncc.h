// Normalised cross-correlation (paper eq. 2) of a template over a target image.
//
// Ours: zero-mean template f', so the numerator is sum f'·w (eq. 4 with B = 0), computed by a
// direct sum for small problems or by a cv::dft correlation in double for large ones; the
// window denominators come from double summed-area tables of the mean-shifted target. Where
// the SAT difference would lose too many digits (window variance tiny against the whole
// target's energy), that position is recomputed by a direct two-pass sum.
// No correlation exists for a flat template or a flat window: CC is 0 there, with a flag;
// never NaN, never a fake 1. Clamping to [-1, 1] happens only after the arithmetic.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/image.h"

namespace lt {

enum class NccMethod {
    Auto,     // direct or Fourier numerator, whichever is cheaper
    Direct,   // numerator by direct double sum
    Fourier,  // numerator by cv::dft correlation in double
    OpenCv,   // cv::matchTemplate(TM_CCOEFF_NORMED) on mean-shifted float data (second opinion)
};

// Standard deviation at or below this fraction of |mean| counts as flat (float data carries
// ~6e-8 relative precision: variation below that is rounding, not structure).
inline constexpr double kNccFlatRelative = 1e-7;
// Flat: no variance, or a standard deviation within kNccFlatRelative of |mean|.
inline bool ncc_is_flat(double sum_sq_dev, double n, double mean) {
    return !(sum_sq_dev > 0.0) || std::sqrt(sum_sq_dev / n) <= kNccFlatRelative * std::abs(mean);
}

// A search's result: the best position and its rival (what a ComputeBackend's search returns).
struct NccPeak {
    bool valid = false;          // false: no candidate position, or every candidate flat
    bool flat_template = false;  // template has no variance: CC reported as 0, never NaN / 1
    int x = 0, y = 0;            // best top-left position, in target pixels
    double cc = 0.0;             // NCC at (x, y)
    glm::dvec2 subpixel{0.0};    // refined top-left position (sub-pixel peak fit)
    double second_cc = 0.0;      // best CC outside `exclusion_px` of the peak (ambiguity)
    int second_x = 0, second_y = 0;  // where (target pixels; meaningful when second_cc > -1)
};

struct NccMap {
    int width = 0, height = 0;         // positions: (target.w - templ.w + 1) x (...h...) or the candidates
    int origin_x = 0, origin_y = 0;    // target pixel of map entry (0, 0)
    std::vector<double> cc;            // row-major, in [-1, 1]; 0 where flat
    std::vector<std::uint8_t> flat;    // 1 where the window is flat
    bool flat_template = false;
    int flat_windows = 0;

    double at(int x, int y) const { return cc[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
    bool is_flat(int x, int y) const { return flat[std::size_t(y) * std::size_t(width) + std::size_t(x)] != 0; }
    bool empty() const { return width <= 0 || height <= 0; }
};

// NCC at every top-left position of `candidates` (target pixels) where the template fits
// inside the target; an empty `candidates` means every such position. The map's origin is
// the clipped candidates' top-left. Empty map when no position fits.
NccMap ncc_map(const ImageF& target, const ImageF& templ, const RectI& candidates = {},
               NccMethod method = NccMethod::Auto);

// Reference: one position by a direct two-pass double sum (tests and exactness guard).
// Sets *flat when the template or the window is flat (CC 0 then).
double ncc_reference(const ImageF& target, const ImageF& templ, int x, int y, bool* flat = nullptr);

// Sub-pixel offset of the peak at map position (bx, by): vertex of a least-squares 2D quadratic
// (with cross term) on the 3x3 neighbourhood, |offset| <= 1; separable parabolas as fallback.
glm::dvec2 subpixel_offset(const NccMap& map, int bx, int by);

// Best position (sub-pixel by subpixel_offset) and the best
// local maximum farther than `exclusion_px` from it (ambiguity); positions in target pixels.
// second_cc is -1 when no other local maximum exists.
NccPeak find_peak(const NccMap& map, double exclusion_px);

}  // namespace lt
