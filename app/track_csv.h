// track.csv as `lungtrack track` writes it: the DESIGN.md columns first, then the tracker's
// diagnostics, then (with ground truth) the truth and the error at the isocentre. One writer for
// `track` and the view's tracker, so a re-track from the view loses no column.
#pragma once
#include <string>
#include <vector>

#include "app/report.h"
#include "core/geometry.h"
#include "io/groundtruth.h"
#include "tracking/tracker.h"

namespace lt {

// Ground truth per projection of the geometry (InputError naming `path` when the rows do not
// match its projections one to one, by index and angle).
std::vector<TruthPoint> match_truth(const std::string& path, const std::vector<GroundTruthRow>& rows,
                                    const CbctGeometry& g);

// The whole file's text; `truth` empty or one point per projection of g.
std::string track_csv(const std::vector<TrackResult>& results, const std::vector<TruthPoint>& truth,
                      const CbctGeometry& g);

// The status column's text (DESIGN.md: ok, recovered, weak, lost, no_tumor) and back; text that
// names no status reads as weak (a row nobody vouches for).
std::string track_status_name(TrackStatus s);
TrackStatus parse_track_status(const std::string& text);

// Fixed-point text ("nan" for NaN), as every column is written.
std::string csv_number(double v, int digits = 4);

}  // namespace lt
