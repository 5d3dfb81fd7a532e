#include "app/track_csv.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/errors.h"
#include "tracking/metrics.h"

namespace lt {

std::string csv_number(double v, int digits) {
    if (std::isnan(v)) return "nan";
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

std::string track_status_name(TrackStatus s) {
    switch (s) {
        case TrackStatus::Ok: return "ok";
        case TrackStatus::Recovered: return "recovered";
        case TrackStatus::Weak: return "weak";
        case TrackStatus::Lost: return "lost";
        case TrackStatus::NoTumor: return "no_tumor";
    }
    return "weak";
}

TrackStatus parse_track_status(const std::string& text) {
    for (TrackStatus s : {TrackStatus::Ok, TrackStatus::Recovered, TrackStatus::Weak, TrackStatus::Lost, TrackStatus::NoTumor})
        if (text == track_status_name(s)) return s;
    return TrackStatus::Weak;
}

std::vector<TruthPoint> match_truth(const std::string& path, const std::vector<GroundTruthRow>& rows,
                                    const CbctGeometry& g) {
    if (rows.size() != g.projections.size())
        throw InputError(path, std::to_string(rows.size()) + " rows for " + std::to_string(g.projections.size()) +
                                   " projections in the geometry");
    std::vector<TruthPoint> truth(rows.size());
    std::vector<bool> seen(rows.size(), false);
    for (const GroundTruthRow& r : rows) {
        if (r.index < 0 || std::size_t(r.index) >= rows.size() || seen[std::size_t(r.index)])
            throw InputError(path, "index " + std::to_string(r.index) + " is out of range or repeated");
        const double da = std::remainder(r.angle_deg - g.projections[std::size_t(r.index)].angle_deg, 360.0);
        if (!(std::abs(da) < 1e-3))
            throw InputError(path, "row " + std::to_string(r.index) + ": angle " + csv_number(r.angle_deg, 3) +
                                       " deg does not match the geometry's " +
                                       csv_number(g.projections[std::size_t(r.index)].angle_deg, 3));
        if (!(std::isfinite(r.u_px) && std::isfinite(r.v_px)))
            throw InputError(path, "row " + std::to_string(r.index) + ": non-finite position");
        seen[std::size_t(r.index)] = true;
        truth[std::size_t(r.index)] = TruthPoint{true, r.u_px, r.v_px};
    }
    return truth;
}

namespace {

std::string csv_row(const TrackResult& r, const TruthPoint* truth, const CbctGeometry& g) {
    std::ostringstream o;
    auto rect = [&](const RectI& q) { o << ',' << q.x << ',' << q.y << ',' << q.w << ',' << q.h; };
    o << r.index << ',' << csv_number(r.angle_deg, 4) << ',' << csv_number(r.u_px) << ',' << csv_number(r.v_px) << ',' << csv_number(r.cc_first, 6)
      << ',' << csv_number(r.cc_second, 6) << ',' << track_status_name(r.status);
    rect(r.first);
    rect(r.second);
    o << ',' << r.window_choice << ',' << csv_number(r.window_score, 6) << ',' << (r.full_search ? 1 : 0) << ','
      << csv_number(r.second_peak_first, 6) << ',' << csv_number(r.anatomy_shift_px.x) << ',' << csv_number(r.anatomy_shift_px.y) << ','
      << csv_number(r.tumor_shift_px.x) << ',' << csv_number(r.tumor_shift_px.y);
    rect(r.window_drr);
    rect(r.tumor_box);
    if (truth) {
        const double e = error_at_iso_mm(g, r.u_px, r.v_px, truth->u_px, truth->v_px);
        o << ',' << csv_number(truth->u_px) << ',' << csv_number(truth->v_px) << ',' << (std::isfinite(e) ? csv_number(e) : "inf");
    }
    o << '\n';
    return o.str();
}

}  // namespace

std::string track_csv(const std::vector<TrackResult>& results, const std::vector<TruthPoint>& truth,
                      const CbctGeometry& g) {
    std::string csv =
        "index,angle_deg,u_px,v_px,cc_first,cc_second,status,first_x,first_y,first_w,first_h,second_x,second_y,"
        "second_w,second_h,window_choice,window_score,full_search,second_peak_first,anatomy_dx_px,anatomy_dy_px,"
        "tumor_dx_px,tumor_dy_px,window_drr_x,window_drr_y,window_drr_w,window_drr_h,tumor_box_x,tumor_box_y,"
        "tumor_box_w,tumor_box_h";
    if (!truth.empty()) csv += ",truth_u_px,truth_v_px,error_mm";
    csv += '\n';
    for (const TrackResult& r : results)
        csv += csv_row(r, truth.empty() || r.index >= truth.size() ? nullptr : &truth[r.index], g);
    return csv;
}

}  // namespace lt
