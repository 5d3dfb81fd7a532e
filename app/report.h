// The tracker's QA report images (`lungtrack track --report`): a projection with both
// windows and the tracked / true positions drawn, and the trajectory (u and v against angle,
// truth and tracked). PNG, written atomically.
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

// Two panels (u_px, v_px against angle_deg): truth as a green line, tracked as red dots,
// untracked projections as grey ticks on the axis. `truth` empty or one per result.
void write_trajectory_png(const std::string& path, const std::vector<TrackResult>& results,
                          const std::vector<TruthPoint>& truth);

}  // namespace lt
