#include "app/track_motion3d.h"

#include <cmath>
#include <map>
#include <sstream>

#include "app/format.h"
#include "app/track_csv.h"

namespace lt {
namespace {

nlohmann::json vec3(const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

nlohmann::json score_json(const Motion3dScore& s) {
    return {{"frames", s.frames},          {"rms_mm", vec3(s.rms_mm)}, {"mean_error_mm", vec3(s.mean_error_mm)},
            {"sd_error_mm", vec3(s.sd_error_mm)}, {"true_sd_mm", vec3(s.true_sd_mm)}};
}

bool truth_has_3d(const std::vector<GroundTruthRow>& rows) {
    for (const GroundTruthRow& r : rows)
        if (r.tumor_mm != glm::dvec3(0.0)) return true;
    return false;
}

}  // namespace

std::vector<Motion3dObservation> trusted_observations(const std::vector<TrackResult>& results) {
    std::vector<Motion3dObservation> obs;
    for (const TrackResult& r : results)
        if ((r.status == TrackStatus::Ok || r.status == TrackStatus::Recovered) && std::isfinite(r.u_px) && std::isfinite(r.v_px))
            obs.push_back({r.index, r.u_px, r.v_px});
    return obs;
}

Motion3dScore score_motion3d(const Motion3dResult& r, const std::vector<GroundTruthRow>& truth) {
    std::map<std::size_t, glm::dvec3> at;
    for (const GroundTruthRow& t : truth) at[std::size_t(t.index)] = t.tumor_mm;
    Motion3dScore s;
    glm::dvec3 sum(0.0), sum2(0.0), err2(0.0);
    for (const Motion3dPoint& p : r.trajectory) {
        const auto it = at.find(p.projection);
        if (it == at.end()) continue;
        const glm::dvec3 e = p.position_mm - it->second;
        err2 += e * e;
        sum += it->second;
        ++s.frames;
    }
    if (s.frames == 0) return s;
    const double n = double(s.frames);
    const glm::dvec3 mean = sum / n;
    for (const Motion3dPoint& p : r.trajectory) {
        const auto it = at.find(p.projection);
        if (it == at.end()) continue;
        const glm::dvec3 d = it->second - mean;
        sum2 += d * d;
    }
    s.rms_mm = glm::sqrt(err2 / n);
    s.true_sd_mm = glm::sqrt(sum2 / n);
    s.mean_error_mm = r.mean_mm - mean;
    s.sd_error_mm = r.sd_mm - s.true_sd_mm;
    return s;
}

std::string motion3d_console_line(const Motion3dOutputs& m) {
    const Motion3dResult& r = m.result;
    std::string s = "  3D (" + to_string(r.method) + ", " + std::to_string(r.frames_used) + " frames";
    if (!r.ok()) s += ", " + to_string(r.status);
    s += ")";
    if (r.frames_used == 0) return s + ": no trusted frames";
    const auto& off = m.block["offset_mm"];
    s += ": mean - plan LR/AP/SI " + format_double("%.2f", off[0].get<double>()) + " / " +
         format_double("%.2f", off[1].get<double>()) + " / " + format_double("%.2f", off[2].get<double>()) +
         " mm, SD " + format_double("%.2f", r.sd_mm.x) + " / " + format_double("%.2f", r.sd_mm.y) + " / " +
         format_double("%.2f", r.sd_mm.z) + " mm";
    return s;
}

Motion3dOutputs motion3d_outputs(const CbctGeometry& g, const std::vector<TrackResult>& results,
                                 const glm::dvec3& planned, const std::string& groundtruth_path,
                                 const Motion3dOptions& opt) {
    Motion3dOutputs out;
    const std::vector<Motion3dObservation> obs = trusted_observations(results);
    out.result = estimate_motion3d(g, obs, planned, opt);
    const Motion3dResult& r = out.result;

    std::ostringstream csv;
    csv << kTrajectory3dHeader << '\n';
    for (const Motion3dPoint& p : r.trajectory)
        csv << p.projection << ',' << csv_number(p.time_s, 4) << ',' << csv_number(p.position_mm.x) << ','
            << csv_number(p.position_mm.y) << ',' << csv_number(p.position_mm.z) << ',' << csv_number(p.sd_mm.x) << ','
            << csv_number(p.sd_mm.y) << ',' << csv_number(p.sd_mm.z) << '\n';
    out.csv = csv.str();

    nlohmann::json& b = out.block;
    b["method"] = to_string(r.method);
    b["status"] = to_string(r.status);
    if (!r.message.empty()) b["message"] = r.message;
    b["frames_used"] = r.frames_used;
    b["rejected_frames"] = r.rejected;  // trusted by the tracker, improbable under the fit
    b["time_ordered"] = r.time_ordered;
    b["planned_centroid_mm"] = vec3(planned);
    const bool have = r.frames_used > 0;  // no frames: no numbers (null, never NaN)
    b["mean_mm"] = have ? vec3(r.mean_mm) : nlohmann::json(nullptr);
    b["offset_mm"] = have ? vec3(r.mean_mm - planned) : nlohmann::json(nullptr);
    b["sd_mm"] = have ? vec3(r.sd_mm) : nlohmann::json(nullptr);
    nlohmann::json range = nlohmann::json::array(), corr = nlohmann::json::array();
    for (int a = 0; a < 3; ++a) {
        range.push_back({r.range_5_95_mm[a].x, r.range_5_95_mm[a].y});
        corr.push_back({r.correlation[a][0], r.correlation[a][1], r.correlation[a][2]});
    }
    b["range_5_95_mm"] = have ? range : nlohmann::json(nullptr);
    b["correlation"] = have ? corr : nlohmann::json(nullptr);
    // Only the likelihood fit has an uncertainty of its mean.
    b["mean_uncertainty_mm"] = r.ok() && r.method != Motion3dMethod::IsoPlane ? vec3(r.mean_uncertainty_mm)
                                                                                : nlohmann::json(nullptr);

    if (groundtruth_path.empty()) return out;
    const std::vector<GroundTruthRow> truth = read_groundtruth_csv(groundtruth_path);
    if (!truth_has_3d(truth)) return out;
    nlohmann::json& s = out.scores;
    for (Motion3dMethod m : {Motion3dMethod::Poulsen, Motion3dMethod::PoulsenSmoothed, Motion3dMethod::IsoPlane}) {
        Motion3dOptions o = opt;
        o.method = m;
        const Motion3dResult e = m == opt.method ? r : estimate_motion3d(g, obs, planned, o);
        s[to_string(m)] = score_json(score_motion3d(e, truth));
        s[to_string(m)]["status"] = to_string(e.status);
    }
    // The method alone, without the tracker's errors: the true 2D positions of the same frames.
    std::vector<Motion3dObservation> exact = obs;
    std::map<std::size_t, const GroundTruthRow*> by_index;
    for (const GroundTruthRow& t : truth) by_index[std::size_t(t.index)] = &t;
    for (Motion3dObservation& o : exact)
        if (by_index.count(o.projection)) o.u_px = by_index[o.projection]->u_px, o.v_px = by_index[o.projection]->v_px;
    Motion3dOptions po = opt;
    po.method = Motion3dMethod::Poulsen;
    const Motion3dResult e = estimate_motion3d(g, exact, planned, po);
    s["poulsen-on-true-2d"] = score_json(score_motion3d(e, truth));
    s["method"] = to_string(r.method);
    return out;
}

}  // namespace lt
