// What the workstation shows: the tracker's per-projection results (track.csv, app/track_csv.h), optional
// ground truth, the marks, and the numbers derived from them (errors at the isocentre,
// automatic misses, success rates).
#pragma once
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "app/annotations.h"
#include "app/track_csv.h"
#include "core/geometry.h"
#include "core/image.h"
#include "io/groundtruth.h"

namespace lt {

// What the tracker saw for one projection (TrackerOptions::keep_images).
struct TrackImages {
    ImageF drr_window;   // the matching window's tumour-free DRR (placed at TrackRow::first)
    ImageF intensified;  // the intensified subregion the second search ran on
    // NCC of the DRR window over the projection around the found place; pixel (i, j) is the
    // window centred on detector pixel (ncc_first_at.x + i, ncc_first_at.y + j).
    ImageF ncc_first;
    RectI ncc_first_at;
    ImageF ncc_second;   // NCC of the tumour template over the intensified region (every position)
};

struct MissCounts {
    std::size_t projections = 0;
    std::size_t marked = 0;        // misses the physicist marked
    std::size_t automatic = 0;     // error > tolerance against ground truth (or untracked)
    std::size_t disagree = 0;      // marked xor automatic
    std::size_t untrusted = 0;     // the tracker's own weak / lost frames
    bool have_truth = false;
    double success_rate() const { return projections ? double(projections - marked) / double(projections) : 0.0; }
    double automatic_success_rate() const {
        return projections ? double(projections - automatic) / double(projections) : 0.0;
    }
};

class SeriesData {
public:
    // rows must be non-empty. truth may be empty; else its indices are matched to the rows.
    SeriesData(CbctGeometry geometry, std::vector<TrackRow> rows, std::vector<GroundTruthRow> truth,
               double tolerance_mm);

    const CbctGeometry& geometry() const { return geometry_; }
    const std::vector<TrackRow>& rows() const { return rows_; }
    std::size_t size() const { return rows_.size(); }
    bool have_truth() const { return have_truth_; }
    double tolerance_mm() const { return tolerance_mm_; }
    // Ground truth centroid for row i (NaN when unknown).
    double truth_u(std::size_t i) const { return truth_u_[i]; }
    double truth_v(std::size_t i) const { return truth_v_[i]; }
    // Tracking error at the isocentre, mm (NaN without truth; +inf when not tracked).
    double error_mm(std::size_t i) const { return error_mm_[i]; }
    bool automatic_miss(std::size_t i) const {
        return have_truth_ && !rows_[i].pending() && std::isfinite(truth_u_[i]) && !(error_mm_[i] <= tolerance_mm_);
    }
    // Over the rows that have a result (status "pending" rows are not counted yet).
    MissCounts counts(const Annotations& marks) const;
    // Replaces the row with the same index (a result arriving from the background tracker).
    // Returns its position, or size() when no row has that index.
    std::size_t set_row(const TrackRow& row);
    std::size_t position_of(int index) const;
    // Seconds between projections (median of time_s steps; 1/15 s when times are missing).
    double frame_interval_s() const { return frame_interval_s_; }

private:
    CbctGeometry geometry_;
    std::vector<TrackRow> rows_;
    bool have_truth_ = false;
    double tolerance_mm_ = 2.0;
    std::vector<double> truth_u_, truth_v_, error_mm_;
    double frame_interval_s_ = 1.0 / 15.0;
    void compute_error(std::size_t i);
};

}  // namespace lt
