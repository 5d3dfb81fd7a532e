// Breathing moves the anatomy, not only the tumour: the diaphragm with the liver dome and the
// abdomen below it, the lower lung with its vessels, the heart and the anterior chest wall
// follow the breathing trace; the spine, the posterior and lateral ribs (the thoracic wall)
// and the couch stay. The lung around the tumour moves as the tumour does (the trace); the
// diaphragm moves further (diaphragm_gain) and later (lag_s). The heart also beats.
//
// Cost: the displacement is a smooth analytic field D(p) times a breathing state (mm of the
// tumour's inferior excursion): the in-phase state s0(t) = −z(t) at and above the tumour's
// level, the lagging s1(t) = −z(t − lag) from the diaphragm down, mixed by a weight λ(z) in
// between. The moving anatomy is split by that weight into two families — (1 − λ)·warp(s)
// and λ·warp(s) — each warped into a few phase volumes (states spaced so no voxel moves more
// than max_step_mm between neighbours) over its box; a projection is the static rest plus,
// per family, the blend of the two phase volumes around its state. Where 0 < λ < 1 the two
// families' intensities mix (a short ghost of the lag, instead of a 2-D set of states). The
// heart beat is analytic (the heart's ellipsoid shrinking in systole against lung).
#pragma once
#include <array>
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
    double reference_z_mm = -25.0;  // level where the lung moves as the trace (the tumour's)
    double lung_ap_gain = 0.4;      // lung AP (anterior on inhale) per mm, as the default trace
    double chest_gain = 0.4;        // anterior chest wall AP per mm
    double lag_s = 0.3;             // the diaphragm follows the trace this much later
    double heart_amplitude_mm = 3.0;  // systolic shrink of the heart's radii
    double heart_period_s = 0.95;
    double heart_phase = 0.0;       // fraction of a beat at t = 0
    double max_step_mm = 0.75;      // largest voxel displacement between phase volumes
};

// The moving structures' landmarks (LPS mm, planning position): where tests and truth look.
glm::dvec3 diaphragm_dome_mm();   // top of the right (liver) dome
glm::dvec3 heart_centre_mm();
glm::dvec3 heart_radii_mm();

// The field's unit displacement (LPS mm per mm of state) at planning position p, and the
// share λ in [0, 1] of it that follows the lagging state.
glm::dvec3 unit_displacement_mm(const glm::dvec3& p_mm, const AnatomyMotionParams& m);
double lag_weight(const glm::dvec3& p_mm, const AnatomyMotionParams& m);
// Displacement (LPS mm) at p for in-phase state s0 and lagging state s1.
glm::dvec3 anatomy_displacement_mm(const glm::dvec3& p_mm, double s0_mm, double s1_mm, const AnatomyMotionParams& m);
// The states at time t: s0 = the tumour's inferior excursion at t, s1 = the same at t − lag.
double lung_state_mm(const BreathingTrace& trace, double t_s);
double diaphragm_state_mm(const BreathingTrace& trace, double t_s, const AnatomyMotionParams& m);
// Systolic contraction in [0, 1] at time t (0: end-diastole, the planning CT's heart).
double heart_contraction(double t_s, const AnatomyMotionParams& m);

// Back-warp of `v` (trilinear, zero outside) to states s0, s1: out(p) = v(p − d(p)).
VolumeF warp_to_state(const VolumeF& v, double s0_mm, double s1_mm, const AnatomyMotionParams& m);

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
    // Projector of family f's moving anatomy (0: in phase, 1: lagging) in state k, built on
    // demand (one warp, cropped to the family's box).
    std::unique_ptr<StaticProjector> moving(int family, int k) const;
    // The heart beat's change of the line integrals over `view` at time t (added into img).
    void add_heartbeat(const ViewGeometry& view, double s0_mm, double s1_mm, double t_s, float delta_mu_per_mm,
                       ImageF& img) const;

private:
    AnatomyMotionParams m_;
    double step_vox_;
    VolumeF mu_;          // the whole anatomy (warps sample it)
    // Per family: the box of its moving voxels, its first voxel in mu_, and on that box the
    // unit field in voxels of mu_ along j and k (it has no x component) and the family's
    // weight (0 where it does not move).
    struct Family {
        GridGeometry crop;
        glm::ivec3 lo{0};
        std::vector<float> unit_dj, unit_dk, weight;
    };
    std::array<Family, 2> families_;
    std::unique_ptr<StaticProjector> rest_;
    std::vector<double> states_mm_;
};

}  // namespace lt::sim
