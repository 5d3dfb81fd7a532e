// track.csv, the one module that knows its format: the row type the view and the report read,
// the strict reader, and the writers. As `lungtrack track` writes it: the DESIGN.md columns
// first, then the tracker's diagnostics, then (with ground truth) the truth and the error at
// the isocentre. One writer for `track` and the view's tracker, so a re-track from the view
// loses no column.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "app/report.h"
#include "core/geometry.h"
#include "io/groundtruth.h"
#include "tracking/tracker.h"

namespace lt {

// The DESIGN.md columns (every reader needs them, in any order), the tracker's diagnostics after
// them, then the ground-truth columns when there is truth.
inline constexpr std::array<const char*, 15> kTrackCsvColumns = {
    "index",   "angle_deg", "u_px",     "v_px",     "cc_first", "cc_second", "status",  "first_x",
    "first_y", "first_w",   "first_h",  "second_x", "second_y", "second_w",  "second_h"};
inline constexpr std::array<const char*, 16> kTrackCsvDiagnostics = {
    "window_choice", "window_score", "full_search",  "second_peak_first", "anatomy_dx_px", "anatomy_dy_px",
    "tumor_dx_px",   "tumor_dy_px",  "window_drr_x", "window_drr_y",      "window_drr_w",  "window_drr_h",
    "tumor_box_x",   "tumor_box_y",  "tumor_box_w",  "tumor_box_h"};
inline constexpr std::array<const char*, 3> kTrackCsvTruth = {"truth_u_px", "truth_v_px", "error_mm"};

// One row as the view and the report know it: the DESIGN.md columns.
struct TrackRow {
    int index = 0;
    double angle_deg = 0.0;
    double u_px = 0.0, v_px = 0.0;  // NaN when the tracker found no tumour
    double cc_first = 0.0, cc_second = 0.0;
    std::string status;             // the tracker's; "pending" while a background run has not reached it
    RectI first, second;            // matching window and tumour box as found (detector pixels)
    bool tracked() const;           // finite centroid
    bool pending() const { return status == "pending"; }
    // The tracker did not vouch for the position (DESIGN.md: only ok and recovered are trusted).
    bool untrusted() const { return status == "weak" || status == "lost"; }
};

// Strict reader of `lungtrack track`'s track.csv: a header naming at least the DESIGN.md
// columns (any order, extra columns ignored), one row per projection, indices unique.
// u/v/cc may be "nan" (no tumour); everything else must be finite. InputError otherwise.
std::vector<TrackRow> read_track_csv(const std::string& path);

// A tracker result in the view's terms, and back (the fields track.csv holds).
TrackRow to_track_row(const TrackResult& r);
TrackResult to_track_result(const TrackRow& r);

// track.csv with the DESIGN.md columns only (what the view knows of rows read from a track.csv), atomic.
void write_track_csv_minimal(const std::string& path, const std::vector<TrackRow>& rows);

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
