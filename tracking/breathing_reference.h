// A tumour-free reference that follows the breathing (issue #12): the planning CT's static
// anatomy (bone: spine, ribs, and everything else dense; and all that lies outside the lungs:
// chest wall, mediastinum, heart, back; renderer/breathing_region.h) stays where the bony first
// search put it, the rest (the lungs with their vessels, the pleura and the diaphragm's dome beside them)
// is shifted by one 2D breathing displacement measured on the projection itself, around the tumour
// (never on it). Moving the static soft tissue too was the largest error left on the clinical
// realistic series: a lateral ray crosses the still mediastinum as well as both breathing lungs.
// The subtraction then cancels the moved vessels and diaphragm that a static reference leaves as
// arcs beside the tumour, without doubling the bone's edges (which moving the whole reference
// with the tumour did). Nothing here knows how the patient breathes:
// the displacement is what the projection shows, fitted by least squares.
#pragma once
#include <vector>

#include "core/geometry.h"
#include "core/image.h"

namespace lt {

struct BreathingShiftOptions {
    double max_shift_px = 24.0;  // the displacement is bounded to this (the search's motion room)
    int iterations = 8;          // Gauss-Newton iterations per start
    bool from_static = true;     // also start from zero displacement
};

struct BreathingShift {
    glm::dvec2 shift_px{0.0};    // the soft anatomy's displacement (window pixels; +v = down the detector)
    double cost = 0.0;           // mean squared residual of the fit at shift_px
    double cost_static = 0.0;    // ... at zero displacement (the static reference)
    bool ok = false;             // fitted (enough pixels, a non-flat reference)
};

// still + soft shifted by `shift` (bilinear; the soft part read at x - shift, clamped to its
// border): the reference for one displacement. still and soft have the same size.
ImageF breathing_reference(const ImageF& still, const ImageF& soft, glm::dvec2 shift);

// The displacement of `soft` that makes still + soft(x - d) explain `proj` best over `region`
// less `exclude` (all images the same size, rects in their pixels), up to a per-frame intensity
// model (tracking/intensify.h's quadratic + plane). Gauss-Newton from each of `starts` (and
// from zero), the lowest cost kept; the soft part is read clamped to its border, as
// breathing_reference reads it, so every displacement is scored over the same pixels. The static
// reference wins ties: a displacement is kept only if it lowers the cost.
BreathingShift estimate_breathing_shift(const ImageF& proj, const ImageF& still, const ImageF& soft,
                                        const RectI& region, const RectI& exclude,
                                        const std::vector<glm::dvec2>& starts,
                                        const BreathingShiftOptions& opts = {});

// w x h samples of `coarse` at (x0 + i / 2, y0 + j / 2), bilinear, the edge repeated: a
// half-resolution image (its pixel c centred on fine pixel 2c + 1/2) brought to full resolution.
ImageF upsample2(const ImageF& coarse, double x0, double y0, int w, int h);

// estimate_breathing_shift at half resolution (2x2 means), then a few iterations at full
// resolution from there: what the tracker runs per pass (a clinical region is ~150² pixels).
BreathingShift measure_breathing_shift(const ImageF& proj, const ImageF& still, const ImageF& soft,
                                       const RectI& region, const RectI& exclude,
                                       const std::vector<glm::dvec2>& starts, const BreathingShiftOptions& opts = {});

}  // namespace lt
