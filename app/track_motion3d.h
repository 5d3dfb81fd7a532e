// `lungtrack track`'s 3D motion outputs (issue #13): DIR/trajectory3d.csv and the summary's
// "motion3d" block (HELPERS.md "Shared contracts"), from the trusted 2D positions (status ok
// or recovered) through tracking/motion3d.h. With a ground truth holding 3D positions, each
// method is also scored against it ("motion3d_groundtruth": ground truth only scores).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/geometry.h"
#include "io/groundtruth.h"
#include "tracking/motion3d.h"
#include "tracking/tracker.h"

namespace lt {

struct Motion3dOutputs {
    Motion3dResult result;
    std::string csv;         // trajectory3d.csv's text
    nlohmann::json block;    // summary.json "motion3d"
    nlohmann::json scores;   // summary.json "motion3d_groundtruth" (null without 3D truth)
};

inline constexpr const char* kTrajectory3dHeader = "index,time_s,x_mm,y_mm,z_mm,sd_lr_mm,sd_ap_mm,sd_si_mm";

// Trusted observations of a track: rows with status ok/recovered and a finite position.
std::vector<Motion3dObservation> trusted_observations(const std::vector<TrackResult>& results);

// groundtruth_path empty: no scores. The truth file is read again here (its 3D columns);
// `track` has already checked that it matches the geometry.
Motion3dOutputs motion3d_outputs(const CbctGeometry& g, const std::vector<TrackResult>& results,
                                 const glm::dvec3& planned_centroid_mm, const std::string& groundtruth_path,
                                 const Motion3dOptions& opt = {});

// One line for the console: method, frames, mean offset from the plan, SD per axis.
std::string motion3d_console_line(const Motion3dOutputs& m);

// Per-axis errors of an estimate against the truth of the frames it used.
struct Motion3dScore {
    std::size_t frames = 0;
    glm::dvec3 rms_mm{0.0};         // per-frame position error, root mean square
    glm::dvec3 mean_error_mm{0.0};  // estimated mean - mean of the true positions
    glm::dvec3 sd_error_mm{0.0};    // estimated SD - SD of the true positions
    glm::dvec3 true_sd_mm{0.0};
};
// truth: one row per projection of the geometry, by index (rows without a match are skipped).
Motion3dScore score_motion3d(const Motion3dResult& r, const std::vector<GroundTruthRow>& truth);

}  // namespace lt
