// The per-miss image of the QA report (app/qa_report.h): a projection with both windows
// and the tracked / true positions drawn. PNG, written atomically.
#pragma once
#include <string>
#include <vector>

#include "core/image.h"
#include "tracking/tracker.h"

namespace lt {

struct TruthPoint {
    bool known = false;
    double u_px = 0.0, v_px = 0.0;
};

// Grey projection (1st..99th percentile window), first window cyan, second window yellow,
// tracked centroid red cross, truth green cross, a caption line at the top.
void write_projection_report_png(const std::string& path, const ImageF& projection, const TrackResult& r,
                                 const TruthPoint& truth, const std::string& caption);

}  // namespace lt
