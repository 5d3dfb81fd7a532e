// Scoring tracked positions against ground truth: distances at the isocentre (detector
// distance x SAD/SID, pixels x pixel_mm), success fractions, median and 95th percentile.
// Ground truth only scores: nothing here feeds back into the tracker.
#pragma once
#include <vector>

#include "core/geometry.h"

namespace lt {

// Distance at the isocentre (mm) between two detector positions (pixels); +inf when either
// position is not finite (an untracked projection counts as a miss of unbounded size).
double error_at_iso_mm(const CbctGeometry& g, double u_px, double v_px, double truth_u_px, double truth_v_px);

struct ErrorSummary {
    int scored = 0;
    double within_1mm = 0.0, within_2mm = 0.0, within_3mm = 0.0;  // fractions of `scored`
    double median_mm = 0.0, p95_mm = 0.0, max_mm = 0.0;           // may be +inf
};

// Linear-interpolated percentile (p in [0, 100]) of values; NaN for none.
double percentile(std::vector<double> values, double p);
ErrorSummary summarize_errors(const std::vector<double>& errors_mm);

}  // namespace lt
