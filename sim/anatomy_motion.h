// Breathing moves the anatomy, not only the tumour: the diaphragm with the liver dome and the
// abdomen below it, the lower lung with its vessels, the heart and the anterior chest wall
// follow the breathing trace (with a lag behind the tumour); the spine, the posterior and
// lateral ribs (the thoracic wall) and the couch stay. The heart also beats.
//
// Cost: the displacement is a smooth analytic field times a scalar breathing state s (mm of
// the tumour's superior-inferior excursion, inhale positive). The anatomy it moves is warped
// into a few phase volumes (states spaced so no voxel moves more than max_step_mm between
// neighbours) over the box where the field is non-zero; a projection is the static rest plus
// the blend of the two phase volumes around its state. The heart beat is analytic (the
// heart's ellipsoid shrinking in systole against lung).
#pragma once
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "core/geometry.h"
#include "core/image.h"
#include "core/volume.h"
#include "sim/breathing.h"
#include "sim/static_projector.h"

namespace lt::sim {

struct AnatomyMotionParams {
    double diaphragm_gain = 1.5;    // diaphragm SI excursion per mm of the tumour's
    double lung_ap_gain = 0.25;     // lung AP (anterior on inhale) per mm
    double chest_gain = 0.4;        // anterior chest wall AP per mm
    double lag_s = 0.3;             // the anatomy follows the trace this much later
    double heart_amplitude_mm = 3.0;  // systolic shrink of the heart's radii
    double heart_period_s = 0.95;
    double heart_phase = 0.0;       // fraction of a beat at t = 0
    double max_step_mm = 0.75;      // largest voxel displacement between phase volumes
};

// The moving structures' landmarks (LPS mm, planning position): where tests and truth look.
glm::dvec3 diaphragm_dome_mm();   // top of the right (liver) dome
glm::dvec3 heart_centre_mm();
glm::dvec3 heart_radii_mm();

// Displacement (LPS mm) of the anatomy at planning position p in breathing state s.
glm::dvec3 anatomy_displacement_mm(const glm::dvec3& p_mm, double state_mm, const AnatomyMotionParams& m);
// Breathing state at time t: the tumour's inferior excursion at t − lag.
double breathing_state_mm(const BreathingTrace& trace, double t_s, const AnatomyMotionParams& m);
// Systolic contraction in [0, 1] at time t (0: end-diastole, the planning CT's heart).
double heart_contraction(double t_s, const AnatomyMotionParams& m);

// Back-warp of `v` (trilinear, zero outside) to state s: out(p) = v(p − d(p)).
VolumeF warp_to_state(const VolumeF& v, double state_mm, const AnatomyMotionParams& m);

class BreathingAnatomy {
public:
    // mu: the static anatomy (1/mm) to be projected; states cover [s_min, s_max].
    BreathingAnatomy(const VolumeF& mu, const AnatomyMotionParams& m, double s_min_mm, double s_max_mm,
                     double step_vox);
    int states() const { return int(states_mm_.size()); }
    double state_mm(int k) const { return states_mm_[std::size_t(k)]; }
    // Phase volume pair around s: s = (1 − w)·state(k) + w·state(k + 1).
    void bracket(double s_mm, int& k, double& w) const;
    const StaticProjector& rest() const { return *rest_; }
    // Projector of the moving anatomy in state k (built on demand: one warp, cropped).
    std::unique_ptr<StaticProjector> moving(int k) const;
    // The heart beat's change of the line integrals over `view` at time t (added into img).
    void add_heartbeat(const ViewGeometry& view, double state_mm, double t_s, float delta_mu_per_mm,
                       ImageF& img) const;

private:
    AnatomyMotionParams m_;
    double step_vox_;
    VolumeF mu_;          // the whole anatomy (warps sample it)
    GridGeometry crop_;   // box of the voxels the field moves
    std::vector<std::uint8_t> moves_;  // on crop_: 1 where the field is non-zero
    std::unique_ptr<StaticProjector> rest_;
    std::vector<double> states_mm_;
};

}  // namespace lt::sim
