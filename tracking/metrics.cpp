#include "tracking/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lt {

double error_at_iso_mm(const CbctGeometry& g, double u_px, double v_px, double truth_u_px, double truth_v_px) {
    if (!(std::isfinite(u_px) && std::isfinite(v_px) && std::isfinite(truth_u_px) && std::isfinite(truth_v_px)))
        return std::numeric_limits<double>::infinity();
    const double du_mm = (u_px - truth_u_px) * g.detector.pixel_u_mm, dv_mm = (v_px - truth_v_px) * g.detector.pixel_v_mm;
    return std::hypot(du_mm, dv_mm) * g.iso_scale();
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * double(v.size() - 1);
    const std::size_t lo = std::size_t(std::floor(pos)), hi = std::min(v.size() - 1, lo + 1);
    const double f = pos - double(lo);
    if (f == 0.0 || v[lo] == v[hi]) return v[lo];  // also keeps inf - inf out
    return v[lo] + f * (v[hi] - v[lo]);
}

ErrorSummary summarize_errors(const std::vector<double>& e) {
    ErrorSummary s;
    s.scored = int(e.size());
    if (e.empty()) return s;
    int n1 = 0, n2 = 0, n3 = 0;
    for (double v : e) {
        n1 += v <= 1.0;
        n2 += v <= 2.0;
        n3 += v <= 3.0;
    }
    s.within_1mm = double(n1) / double(e.size());
    s.within_2mm = double(n2) / double(e.size());
    s.within_3mm = double(n3) / double(e.size());
    s.median_mm = percentile(e, 50.0);
    s.p95_mm = percentile(e, 95.0);
    s.max_mm = *std::max_element(e.begin(), e.end());
    return s;
}

}  // namespace lt
