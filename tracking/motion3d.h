// The tumour's 3D motion from its 2D track (issue #13, docs/motion3d.md).
//
// Poulsen et al., Med. Phys. 35(10) 2008: the tumour position is a 3D Gaussian N(mean, Σ);
// each projection sees it on a ray, so the density of a detector point is the integral of
// the Gaussian along that ray, i.e. the Gaussian projected onto the detector. Mean (3) and Σ
// (6, through its Cholesky factor) are fitted by maximum likelihood to every trusted 2D
// position at once; then each projection's 3D position is the most probable point of the
// Gaussian on its ray. The rotating gantry makes the depth along each ray observable through
// Σ's correlations (SI motion seen at one angle tells the AP motion seen edge-on at another).
//
// Also here: the naive baseline (each ray cut by the plane through the planned centroid
// perpendicular to the central axis) and a temporal smoother of Poulsen's trajectory, which
// docs/motion3d.md compares on the phantoms. No app code; nothing here reads files.
#pragma once
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/geometry.h"

namespace lt {

enum class Motion3dMethod {
    Poulsen,          // ML 3D Gaussian + most probable point on each ray (the default)
    PoulsenSmoothed,  // Poulsen, then each position averaged with its time neighbours
    IsoPlane,         // naive baseline: each ray at the planned centroid's depth
};
std::string to_string(Motion3dMethod m);       // "poulsen", "poulsen-smoothed", "iso-plane"
Motion3dMethod parse_motion3d_method(const std::string& s);  // UsageError for anything else

// One trusted 2D position (status ok or recovered) of projection `projection` of the geometry.
struct Motion3dObservation {
    std::size_t projection = 0;  // index into CbctGeometry::projections
    double u_px = 0.0, v_px = 0.0;
};

struct Motion3dOptions {
    Motion3dMethod method = Motion3dMethod::Poulsen;
    // The tracker's measurement noise (SD per detector axis, mm at the isocentre), added to
    // each projected covariance. It is not identifiable from the positions (on the detector
    // it looks like isotropic motion), so it is a prior: 0.25 mm is the tracker's precision on
    // the phantoms (docs/benchmarks.md: median 2D error 0.24-0.41 mm); docs/motion3d.md has the
    // trade (too much shrinks the SDs, too little adds the noise to them).
    double measurement_sd_mm = 0.25;
    // PoulsenSmoothed: Gaussian kernel SD in seconds (frames when the scan has no times);
    // neighbours in time only, never across a gap.
    double smooth_sd_s = 0.2;
    double smooth_sd_frames = 1.0;
    // A frame whose detector position is this improbable under the fitted Gaussian
    // (chi-square, 2 degrees of freedom: 1e-6 is 5.3 SD; 660 Gaussian frames lose one in ~1500
    // scans) is a tracking failure that got a trusted status: it leaves the fit and the
    // trajectory (Motion3dResult::rejected). 0: keep every frame.
    double outlier_p = 1e-6;
    // Fewer frames than this: no fit (status TooFewFrames). 9 parameters need more than 9.
    std::size_t min_frames = 12;
    // The rays' directions must span at least this arc (degrees) for depth to be observable.
    double min_arc_deg = 10.0;
};

enum class Motion3dStatus {
    Ok,
    TooFewFrames,    // fewer trusted frames than min_frames (baseline positions only, if any)
    NarrowArc,       // the rays do not span min_arc_deg (baseline positions only)
    NotConverged,    // the likelihood fit did not converge (baseline positions only)
};
std::string to_string(Motion3dStatus s);  // "ok", "too_few_frames", "narrow_arc", "not_converged"

struct Motion3dPoint {
    std::size_t projection = 0;
    double time_s = 0.0;
    double angle_deg = 0.0;
    glm::dvec3 position_mm{0.0};  // patient coordinates (LPS)
    glm::dvec3 sd_mm{0.0};        // per-axis SD of this position given its ray (lr, ap, si); 0 for the baseline
    // The previous point is its neighbour in time (the next projection, no pause): plots draw
    // a line from it and the smoother reaches across; false after an excluded frame or a gap.
    bool continues = false;
};

struct Motion3dResult {
    Motion3dStatus status = Motion3dStatus::TooFewFrames;
    std::string message;             // why, when status != Ok
    Motion3dMethod method = Motion3dMethod::Poulsen;  // what produced `trajectory` (IsoPlane on a fallback)
    std::size_t frames_used = 0;     // observations in the trajectory (rejected ones not)
    std::vector<std::size_t> rejected;  // projections left out as outliers (Motion3dOptions::outlier_p)
    bool time_ordered = false;       // false: geometry has no times; trajectory in acquisition (angle) order
    // The motion model. Poulsen: the fitted Gaussian. IsoPlane: the trajectory's sample moments.
    glm::dvec3 mean_mm{0.0};
    glm::dmat3 covariance_mm2{0.0};  // [col][row] as glm; symmetric
    glm::dvec3 sd_mm{0.0};
    glm::dmat3 correlation{1.0};     // 0 off the diagonal where an SD is 0
    std::array<glm::dvec2, 3> range_5_95_mm{};  // per axis, over the trajectory's positions
    // SD of mean_mm's estimate: sandwich (robust) covariance with the per-frame scores summed
    // over blocks of consecutive frames, so breathing's correlation in time is not counted as
    // independent evidence. Model-based (inverse Hessian) beside it. Both 0 when unknown.
    glm::dvec3 mean_uncertainty_mm{0.0};
    glm::dvec3 mean_uncertainty_model_mm{0.0};
    int iterations = 0;
    double neg_log_likelihood = 0.0;
    std::vector<Motion3dPoint> trajectory;  // time order (or acquisition order), one per observation
    bool ok() const { return status == Motion3dStatus::Ok; }
};

// The estimate from trusted observations (each projection at most once; out-of-range
// projection indices or non-finite positions: std::invalid_argument). planned_centroid_mm:
// the label's centroid in the planning CT (the baseline's depth and the fallback's).
// Never returns NaN: a case that cannot be fitted says so in status and falls back to the
// baseline's positions (none when there are no observations).
Motion3dResult estimate_motion3d(const CbctGeometry& g, const std::vector<Motion3dObservation>& obs,
                                 const glm::dvec3& planned_centroid_mm, const Motion3dOptions& opt = {});

// --- building blocks (tested on their own) ---

// Detector pixel (c, r) of world point x and d(c, r)/dx (2 rows of 3), exact for the
// geometry's perspective projection. False when x is not in front of the source.
bool project_with_jacobian(const ViewGeometry& v, const glm::dvec3& x_mm, glm::dvec2& cr, glm::dmat3x2& jac);

// The most probable point of N(mean, Σ) on the ray (Σ positive definite).
glm::dvec3 most_probable_on_ray(const Ray& ray, const glm::dvec3& mean_mm, const glm::dmat3& covariance_mm2);

// Least-squares intersection of rays (the point nearest all of them); false when they are
// (nearly) parallel.
bool ray_intersection(const std::vector<Ray>& rays, glm::dvec3& point_mm);

}  // namespace lt
