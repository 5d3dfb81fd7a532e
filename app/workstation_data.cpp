#include "app/workstation_data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/errors.h"

namespace lt {


SeriesData::SeriesData(CbctGeometry geometry, std::vector<TrackRow> rows, std::vector<GroundTruthRow> truth,
                       double tolerance_mm)
    : geometry_(std::move(geometry)), rows_(std::move(rows)), tolerance_mm_(tolerance_mm) {
    if (rows_.empty()) throw UsageError("no tracking results to show");
    for (const TrackRow& r : rows_)
        if (std::size_t(r.index) >= geometry_.projections.size())
            throw UsageError("track.csv index " + std::to_string(r.index) + " is outside the geometry's " +
                             std::to_string(geometry_.projections.size()) + " projections (wrong --geometry?)");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    truth_u_.assign(rows_.size(), nan);
    truth_v_.assign(rows_.size(), nan);
    error_mm_.assign(rows_.size(), nan);
    std::map<int, const GroundTruthRow*> by_index;
    for (const auto& t : truth) by_index[t.index] = &t;
    have_truth_ = !truth.empty();
    for (std::size_t i = 0; i < rows_.size(); ++i) {
        auto it = by_index.find(rows_[i].index);
        if (it == by_index.end()) continue;
        truth_u_[i] = it->second->u_px;
        truth_v_[i] = it->second->v_px;
        compute_error(i);
    }
    std::vector<double> steps;
    for (std::size_t i = 1; i < rows_.size(); ++i) {
        const double dt = geometry_.projections[std::size_t(rows_[i].index)].time_s -
                          geometry_.projections[std::size_t(rows_[i - 1].index)].time_s;
        if (dt > 0 && std::isfinite(dt)) steps.push_back(dt);
    }
    if (!steps.empty()) {
        std::nth_element(steps.begin(), steps.begin() + std::ptrdiff_t(steps.size() / 2), steps.end());
        frame_interval_s_ = steps[steps.size() / 2];
    }
}

void SeriesData::compute_error(std::size_t i) {
    const double pu = geometry_.detector.pixel_u_mm, pv = geometry_.detector.pixel_v_mm, iso = geometry_.iso_scale();
    const TrackRow& r = rows_[i];
    if (!std::isfinite(truth_u_[i]) || r.pending()) {
        error_mm_[i] = std::numeric_limits<double>::quiet_NaN();
        return;
    }
    error_mm_[i] = r.tracked() ? std::hypot((r.u_px - truth_u_[i]) * pu, (r.v_px - truth_v_[i]) * pv) * iso
                               : std::numeric_limits<double>::infinity();
}

std::size_t SeriesData::position_of(int index) const {
    auto it = std::lower_bound(rows_.begin(), rows_.end(), index, [](const TrackRow& r, int k) { return r.index < k; });
    return (it != rows_.end() && it->index == index) ? std::size_t(it - rows_.begin()) : rows_.size();
}

std::size_t SeriesData::set_row(const TrackRow& row) {
    const std::size_t i = position_of(row.index);
    if (i == rows_.size()) return i;
    rows_[i] = row;
    compute_error(i);
    return i;
}

MissCounts SeriesData::counts(const Annotations& marks) const {
    MissCounts c;
    c.have_truth = have_truth_;
    for (std::size_t i = 0; i < rows_.size(); ++i) {
        if (rows_[i].pending()) continue;
        ++c.projections;
        const bool marked = marks.is_miss(rows_[i].index), automatic = automatic_miss(i);
        c.marked += marked;
        c.automatic += automatic;
        c.disagree += have_truth_ && (marked != automatic);
        c.untrusted += rows_[i].untrusted();
    }
    return c;
}

}  // namespace lt
