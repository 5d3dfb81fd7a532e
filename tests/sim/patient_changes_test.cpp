// The patient who differs from the planning CT (issue #12), each change against an oracle
// of its own: the planning scan's kernel and noise, the setup error's geometry, the breathing
// anatomy's field (spine still, diaphragm ahead of the tumour in amplitude, behind it in
// phase, the lung around the tumour with it), the phase volumes against a direct warp, and the changed tumour's volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "renderer/attenuation.h"
#include "sim/anatomy_motion.h"
#include "sim/breathing.h"
#include "sim/detector_physics.h"
#include "sim/phantom_thorax.h"
#include "sim/planning_scan.h"
#include "sim/setup_error.h"
#include "sim/static_projector.h"

using namespace lt;
using namespace lt::sim;

namespace {

GridGeometry grid_of(std::array<int, 3> n, glm::dvec3 spacing, glm::dvec3 centre) {
    GridGeometry g;
    g.size = n;
    g.spacing_mm = spacing;
    g.origin_mm = centre - 0.5 * glm::dvec3(n[0] - 1, n[1] - 1, n[2] - 1) * spacing;
    return g;
}

// The small preset's CT grid, coarser along z (fast), centred on the rll tumour.
GridGeometry thorax_grid() { return grid_of({96, 96, 64}, {4.8, 4.8, 5.0}, {0.0, 10.0, -25.0}); }

CbctGeometry cbct(glm::dvec3 iso, int cols, double pixel_mm) {
    CbctGeometry g;
    g.detector = DetectorSpec{cols, cols, pixel_mm, pixel_mm};
    g.isocenter_mm = iso;
    return g;
}

double mean(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / double(v.size());
}

}  // namespace

TEST(SimPlanningScan, KernelNoiseAndCalibrationAreThoseAsked) {
    // A voxel-exact step, lung | soft tissue, with a bone slab beyond: the planning CT's
    // profile across the step is the kernel's cumulative taps, its noise in flat regions has
    // the asked sigma, and its HU follow the scanner's calibration, not the truth.
    const GridGeometry g = grid_of({48, 40, 40}, {1.0, 1.0, 1.0}, {0.0, 0.0, 0.0});
    VolumeF truth(g, -800.0f);
    for (int k = 0; k < 40; ++k)
        for (int j = 0; j < 40; ++j)
            for (int i = 24; i < 48; ++i) truth.at(i, j, k) = i < 38 ? 40.0f : 800.0f;
    PlanningScanParams p;  // defaults: kernel 0.9 mm, noise 10 HU
    const VolumeF ct = planning_ct(truth, p, 7);
    const double lung = planning_ct_hu(-800.0, p), soft = planning_ct_hu(40.0, p), bone = planning_ct_hu(800.0, p);
    EXPECT_NEAR(lung, -816.0, 1e-9);
    EXPECT_NEAR(soft, 40.8, 1e-9);
    EXPECT_NEAR(bone, 102.0 + 0.88 * 700.0, 1e-9);

    // Edge profile, averaged over the 40 x 40 voxels of each column (noise averages out).
    const std::vector<double> taps = gaussian_taps(p.kernel_sigma_mm);
    const int rad = int(taps.size() / 2);
    for (int i = 20; i <= 28; ++i) {
        double sum = 0.0;
        for (int k = 0; k < 40; ++k)
            for (int j = 0; j < 40; ++j) sum += ct.at(i, j, k);
        double frac = 0.0;  // share of the kernel on the tissue side
        for (int d = -rad; d <= rad; ++d)
            if (i + d >= 24) frac += taps[std::size_t(d + rad)];
        const double expect = lung + frac * (soft - lung);
        if (!(std::abs(sum / 1600.0 - expect) < 2.0)) ADD_FAILURE() << "column " << i << ": " << sum / 1600.0 << " vs " << expect;
    }
    // The kernel is smoother than the truth's sharp edge: a voxel off the edge is blurred by
    // more than 10 % of the step.
    EXPECT_GT(ct.at(23, 20, 20) - lung, 0.1 * (soft - lung));

    // Noise inside the flat soft tissue (away from both edges): sigma as asked, mean calibrated.
    std::vector<double> v;
    for (int k = 5; k < 35; ++k)
        for (int j = 5; j < 35; ++j)
            for (int i = 28; i < 34; ++i) v.push_back(ct.at(i, j, k));
    const double m = mean(v);
    double var = 0.0;
    for (double x : v) var += (x - m) * (x - m);
    const double sd = std::sqrt(var / double(v.size() - 1));
    EXPECT_NEAR(m, soft, 1.0);
    EXPECT_NEAR(sd, p.noise_hu, 1.5);  // integer rounding adds 0.29 HU in quadrature
    // Another seed, another realisation: the two noise fields are uncorrelated.
    const VolumeF other = planning_ct(truth, p, 8);
    double cov = 0.0, va = 0.0, vb = 0.0;
    for (int k = 5; k < 35; ++k)
        for (int j = 5; j < 35; ++j)
            for (int i = 28; i < 34; ++i) {
                const double a = ct.at(i, j, k) - soft, b = other.at(i, j, k) - soft;
                cov += a * b, va += a * a, vb += b * b;
            }
    EXPECT_LT(std::abs(cov / std::sqrt(va * vb)), 0.1);
    // The planning scan sees bone unlike the CBCT: the bone/soft attenuation ratio of the CT
    // (through the DRR's water line) and of the CBCT's effective energy differ by over 10 %.
    const EnergyModel cbct_energy;
    const double ratio_ct = hu_to_mu(float(bone)) / hu_to_mu(float(soft));
    const double ratio_cbct = cbct_energy.mu(800.0) / cbct_energy.mu(40.0);
    EXPECT_GT(ratio_cbct / ratio_ct, 1.1);
}

TEST(SimPlanningScan, TheWrittenCtIsAnotherScanOfTheTruePatient) {
    // On the thorax: the planning CT differs from the projected anatomy (static_hu, with the
    // simulator's own noise) by the other noise realisation, not by a shared one.
    PhantomParams pp;
    pp.keep_true_ct = true;
    Phantom ph = build_phantom(pp, thorax_grid());
    ASSERT_EQ(ph.true_ct_hu.voxels.size(), ph.ct_hu.voxels.size());
    PlanningScanParams scan;
    const VolumeF ct = planning_ct(ph.true_ct_hu, scan, 1);
    // In the liver (flat, 55 HU) far from its edges: CT − truth has the planning noise; the old
    // CT (shared noise) minus the projected anatomy was exactly zero there.
    std::vector<double> d_new, d_old;
    for (int k = 0; k < 64; ++k)
        for (int j = 0; j < 96; ++j)
            for (int i = 0; i < 96; ++i) {
                const glm::dvec3 p = ct.grid.index_to_world(glm::dvec3(i, j, k));
                if (glm::length((p - glm::dvec3(-70, 10, -165)) / glm::dvec3(45, 40, 25)) > 1.0) continue;
                d_new.push_back(ct.at(i, j, k) - ph.static_hu.at(i, j, k));
                d_old.push_back(ph.ct_hu.at(i, j, k) - ph.static_hu.at(i, j, k));
            }
    ASSERT_GT(d_new.size(), 200u);
    const double m = mean(d_new);
    double var = 0.0;
    for (double x : d_new) var += (x - m) * (x - m);
    const double sd = std::sqrt(var / double(d_new.size() - 1));
    // Two independent realisations: sqrt(10² + 8²) = 12.8 HU; mean: the calibration 55 → 56.1.
    EXPECT_NEAR(sd, std::hypot(scan.noise_hu, pp.ct_noise_hu), 2.0);
    EXPECT_NEAR(m, 0.02 * 55.0, 1.0);
    for (double x : d_old) ASSERT_EQ(x, 0.0);
}

TEST(SimSetupError, RoomAndPatientFramesAreInverse) {
    SetupError e;
    e.isocenter_mm = {-75, 35, -25};
    e.shift_mm = {3, -2, 4};
    e.rotation_deg = {0, 0, 90};
    // +90° about z takes +x to +y (right-handed), about the isocentre, then the shift.
    const glm::dvec3 q = e.to_room(e.isocenter_mm + glm::dvec3(10, 0, 0));
    EXPECT_LT(glm::length(q - (e.isocenter_mm + glm::dvec3(0, 10, 0) + e.shift_mm)), 1e-9);
    e.rotation_deg = {1.5, -2.0, 0.7};
    const glm::dvec3 p(-60, 10, 5);
    EXPECT_LT(glm::length(e.to_planned(e.to_room(p)) - p), 1e-9);
    // A point of the patient projects through the patient-frame view where its room position
    // projects through the planned view: the view transform is the setup error's inverse.
    const CbctGeometry g = cbct(e.isocenter_mm, 128, 1.6);
    for (double angle : {0.0, 37.0, 90.0, -145.0}) {
        const ViewGeometry room = ViewGeometry::make(g, angle);
        const ViewGeometry patient = e.view_in_patient(room);
        glm::dvec2 a, b;
        ASSERT_TRUE(room.project(e.to_room(p), a));
        ASSERT_TRUE(patient.project(p, b));
        EXPECT_LT(glm::length(a - b), 1e-9) << angle;
    }
    // Random errors stay within their limits and differ between seeds.
    const SetupError r1 = random_setup_error(1, 5.0, 2.0, {}), r2 = random_setup_error(2, 5.0, 2.0, {});
    for (const SetupError& r : {r1, r2}) {
        EXPECT_LE(glm::length(r.shift_mm), 5.0 + 1e-12);
        EXPECT_GE(glm::length(r.shift_mm), 2.0 - 1e-12);
        for (int a = 0; a < 3; ++a) EXPECT_LE(std::abs(r.rotation_deg[a]), 2.0);
    }
    EXPECT_NE(r1.shift_mm, r2.shift_mm);
}

TEST(SimSetupError, AShiftMovesTheProjectedBoneByItsMagnifiedLength) {
    // A bone-like ball 10 mm posterior of the isocentre, projected at θ = 0 (source anterior):
    // shifting the patient 5 mm superior moves its shadow 5·SID/(SAD + 10)/pv rows up (v̂ is
    // −z), 3 mm left moves it along û = +x.
    const GridGeometry grid = grid_of({64, 64, 64}, {1.0, 1.0, 1.0}, {0.0, 10.0, 0.0});
    VolumeF mu(grid, 0.0f);
    for (int k = 0; k < 64; ++k)
        for (int j = 0; j < 64; ++j)
            for (int i = 0; i < 64; ++i)
                if (glm::length(grid.index_to_world(glm::dvec3(i, j, k)) - glm::dvec3(0, 10, 0)) < 12.0) mu.at(i, j, k) = 0.04f;
    const StaticProjector proj(mu);
    const CbctGeometry g = cbct({0, 0, 0}, 96, 1.6);
    auto centroid = [&](const ViewGeometry& v) {
        const ImageF img = proj.project(v);
        double s = 0, sc = 0, sr = 0;
        for (int r = 0; r < img.height; ++r)
            for (int c = 0; c < img.width; ++c) s += img.at(c, r), sc += img.at(c, r) * c, sr += img.at(c, r) * r;
        return glm::dvec2(sc / s, sr / s);
    };
    SetupError e;
    const ViewGeometry room = ViewGeometry::make(g, 0.0);
    const glm::dvec2 c0 = centroid(e.view_in_patient(room));
    e.shift_mm = {3.0, 0.0, 5.0};
    const glm::dvec2 c1 = centroid(e.view_in_patient(room));
    const double px_per_mm = g.sid_mm / (g.sad_mm + 10.0) / 1.6;
    EXPECT_NEAR(c1.x - c0.x, 3.0 * px_per_mm, 0.05);
    EXPECT_NEAR(c1.y - c0.y, -5.0 * px_per_mm, 0.05);
}

TEST(SimSetupError, RaysAlmostParallelToTheSlicesThatMissAreSkipped) {
    // A rotation of 1e-8° about z tilts the central detector column's rays by ~1e-10 off a
    // grid axis: where they miss the non-zero block, their slice limits lie near 1e10, beyond
    // int (they crashed the projector in issue #12's realistic series).
    const GridGeometry grid = grid_of({40, 40, 40}, {2.0, 2.0, 2.0}, {0.0, 0.0, 0.0});
    VolumeF mu(grid, 0.0f);
    for (int k = 0; k < 40; ++k)
        for (int j = 30; j < 40; ++j)
            for (int i = 30; i < 40; ++i) mu.at(i, j, k) = 0.02f;  // x, y > 20 mm only
    const StaticProjector proj(mu);
    SetupError e;
    e.rotation_deg = {0.0, 0.0, 1e-8};
    for (double angle : {0.0, 90.0, 180.0, -90.0}) {
        const ViewGeometry v = e.view_in_patient(ViewGeometry::make(cbct({0, 0, 0}, 65, 1.6), angle));
        const ImageF img = proj.project(v);
        for (int r = 0; r < img.height; ++r) ASSERT_EQ(img.at(32, r), 0.0f) << angle;  // the central column misses
        double most = 0.0;
        for (float x : img.px) most = std::max(most, double(x));
        EXPECT_GT(most, 0.3) << angle;  // the block is seen elsewhere
    }
}

TEST(SimAnatomyMotion, SpineRibsAndCouchStayTheDiaphragmMovesMoreThanTheTumour) {
    AnatomyMotionParams m;
    m.reference_z_mm = -25.0;
    const double s = 12.0;
    // Still: vertebral bodies, processes, the posterior rib arcs, the couch, at every level.
    for (double z : {-150.0, -60.0, -25.0, 40.0, 120.0})
        for (const glm::dvec3 p : {glm::dvec3(0, 45, z), glm::dvec3(25, 45, z), glm::dvec3(-32, 74, z),
                                   glm::dvec3(0, 100, z), glm::dvec3(52, 96, z), glm::dvec3(-130, 45, z),
                                   glm::dvec3(0, 140, z), glm::dvec3(-200, 160, z)})
            EXPECT_EQ(anatomy_displacement_mm(p, s, s, m), glm::dvec3(0.0)) << p.x << "," << p.y << "," << p.z;
    // The lung at the tumour's level moves as the tumour; the liver dome 1.5 times as far.
    const glm::dvec3 at_tumor = anatomy_displacement_mm({-75, 20, -25}, s, s, m);
    EXPECT_NEAR(at_tumor.z, -s, 1e-9);
    EXPECT_NEAR(anatomy_displacement_mm(diaphragm_dome_mm(), s, s, m).z, -m.diaphragm_gain * s, 0.05 * s);
    EXPECT_LT(anatomy_displacement_mm(heart_centre_mm(), s, s, m).z, -0.5 * s);
    EXPECT_LT(anatomy_displacement_mm({0, -105, -40}, s, s, m).y, -0.3 * s);  // anterior chest wall rises
    EXPECT_EQ(anatomy_displacement_mm({-75, 20, -25}, 0.0, 0.0, m), glm::dvec3(0.0));
    // The lung at the tumour's level follows the in-phase state only, the dome the lagging one.
    EXPECT_EQ(anatomy_displacement_mm({-75, 20, -25}, s, 0.0, m), at_tumor);
    EXPECT_EQ(anatomy_displacement_mm(diaphragm_dome_mm(), s, 0.0, m), glm::dvec3(0.0));

    // In time: the anatomy's state lags the tumour's excursion by lag_s.
    BreathingParams bp;
    bp.period_variation = bp.amplitude_variation = 0.0;
    bp.drift_si_mm_per_min = 0.0;
    const BreathingTrace trace = BreathingTrace::lujan(bp, 60.0);
    auto at = [&](const glm::dvec3& p, double t) {
        return anatomy_displacement_mm(p, lung_state_mm(trace, t), diaphragm_state_mm(trace, t, m), m).z;
    };
    // The lag maximising the correlation of a point's SI motion with the tumour's.
    auto best_lag = [&](const glm::dvec3& p) {
        double best = -1e300, lag_best = 0.0;
        for (double lag = -1.0; lag <= 1.0 + 1e-9; lag += 0.05) {
            double corr = 0.0;
            for (double t = 5.0; t < 45.0; t += 0.05) corr += at(p, t + lag) * trace.displacement_mm(t).z;
            if (corr > best) best = corr, lag_best = lag;
        }
        return lag_best;
    };
    EXPECT_NEAR(best_lag(diaphragm_dome_mm()), m.lag_s, 0.051);
    EXPECT_NEAR(best_lag({-75, 20, -25}), 0.0, 0.051);
    double tumour_pp = 0.0, dome_pp = 0.0;
    for (double t = 5.0; t < 45.0; t += 0.05) {
        tumour_pp = std::max(tumour_pp, -trace.displacement_mm(t).z);
        dome_pp = std::max(dome_pp, -at(diaphragm_dome_mm(), t));
    }
    EXPECT_GT(dome_pp, 1.4 * tumour_pp);
}

TEST(SimAnatomyMotion, WarpedThoraxMovesTheDomeAndNotTheSpine) {
    const Phantom ph = build_phantom(PhantomParams{}, thorax_grid());
    AnatomyMotionParams m;
    m.reference_z_mm = ph.tumor.centroid_mm.z;
    const double s = 10.0;
    const VolumeF moved = warp_to_state(ph.static_hu, s, s, m);
    const GridGeometry& g = moved.grid;
    // Bone near the spine and the couch: the same voxels, exactly.
    int bone = 0;
    for (int k = 0; k < g.size[2]; ++k)
        for (int j = 0; j < g.size[1]; ++j)
            for (int i = 0; i < g.size[0]; ++i) {
                const glm::dvec3 p = g.index_to_world(glm::dvec3(i, j, k));
                const bool spine = std::abs(p.x) < 35.0 && p.y > 20.0 && ph.static_hu.at(i, j, k) > 200.0f;
                const bool posterior_bone = p.y > 66.0 && ph.static_hu.at(i, j, k) > 200.0f;
                if (!spine && !posterior_bone && p.y < 128.0) continue;
                ++bone;
                ASSERT_EQ(moved.at(i, j, k), ph.static_hu.at(i, j, k)) << p.x << "," << p.y << "," << p.z;
            }
    EXPECT_GT(bone, 500);
    // The liver dome: in the column through its top, averaged over 3 x 3 columns (vessels),
    // the first crossing of -300 HU upwards from the liver; 1.5·s lower once moved.
    auto dome_z = [&](const VolumeF& v) {
        const glm::dvec3 c = g.world_to_index(diaphragm_dome_mm());
        const int i0 = int(std::lround(c.x)), j0 = int(std::lround(c.y));
        auto hu = [&](int k) {
            double sum = 0.0;
            for (int j = j0 - 1; j <= j0 + 1; ++j)
                for (int i = i0 - 1; i <= i0 + 1; ++i) sum += v.at(i, j, k);
            return sum / 9.0;
        };
        for (int k = 0; k + 1 < g.size[2]; ++k)
            if (hu(k) >= -300.0 && hu(k + 1) < -300.0) {
                const double f = (hu(k) + 300.0) / (hu(k) - hu(k + 1));
                return g.index_to_world(glm::dvec3(i0, j0, k + f)).z;
            }
        return 1e30;
    };
    EXPECT_NEAR(dome_z(moved) - dome_z(ph.static_hu), -m.diaphragm_gain * s, 2.0);
}

TEST(SimAnatomyMotion, PhaseVolumesBlendToTheDirectWarp) {
    // The simulator's projection (static rest + two phase volumes blended) against the
    // projection of the anatomy warped directly to the state: exact at a phase volume's state,
    // within 2 % of the moving anatomy's contrast between them.
    const Phantom ph = build_phantom(PhantomParams{}, thorax_grid());
    const EnergyModel energy;
    VolumeF mu = ph.static_hu;
    for (auto& v : mu.voxels) v = energy.mu(v);
    AnatomyMotionParams m;
    m.reference_z_mm = ph.tumor.centroid_mm.z;
    const BreathingAnatomy anatomy(mu, m, 0.0, 12.0, 1.0);
    ASSERT_GE(anatomy.states(), 6);
    const ViewGeometry view = ViewGeometry::make(cbct(ph.tumor.centroid_mm, 64, 3.2), 90.0);
    const ImageF rest = anatomy.rest().project(view);
    const int k = anatomy.states() / 2;
    const auto a0 = anatomy.moving(0, k), b0 = anatomy.moving(0, k + 1);
    const auto a1 = anatomy.moving(1, k), b1 = anatomy.moving(1, k + 1);
    const ImageF pa0 = a0->project(view), pb0 = b0->project(view), pa1 = a1->project(view), pb1 = b1->project(view);
    const double sk = anatomy.state_mm(k);
    const ImageF direct_k = StaticProjector(warp_to_state(mu, sk, sk, m)).project(view);
    const double s_mid = 0.5 * (anatomy.state_mm(k) + anatomy.state_mm(k + 1));
    int kk;
    double w;
    anatomy.bracket(s_mid, kk, w);
    EXPECT_EQ(kk, k);
    EXPECT_NEAR(w, 0.5, 1e-9);
    const ImageF direct_mid = StaticProjector(warp_to_state(mu, s_mid, s_mid, m)).project(view);
    const ImageF still = StaticProjector(mu).project(view);
    double err_k = 0.0, err_mid = 0.0, moved = 0.0, lagging = 0.0;
    for (std::size_t q = 0; q < rest.px.size(); ++q) {
        err_k = std::max(err_k, double(std::abs(rest.px[q] + pa0.px[q] + pa1.px[q] - direct_k.px[q])));
        const double blend = rest.px[q] + (1.0 - w) * (pa0.px[q] + pa1.px[q]) + w * (pb0.px[q] + pb1.px[q]);
        err_mid = std::max(err_mid, std::abs(blend - direct_mid.px[q]));
        moved = std::max(moved, double(std::abs(direct_mid.px[q] - still.px[q])));
        lagging = std::max(lagging, double(pa1.px[q]));
    }
    EXPECT_LT(err_k, 1e-4);
    EXPECT_GT(moved, 0.5);  // the breathing changes the projection (line integrals, mu·mm)
    EXPECT_LT(err_mid, 0.02 * moved);
    EXPECT_GT(lagging, 1.0);  // the lagging family holds the diaphragm and liver

    // The heart beat: the shadow shrinks at the heart's edge only, by at most the contrast
    // times twice the radius change along a chord.
    ImageF beat(view.cols, view.rows, 0.0f);
    const float delta = energy.mu(40.0) - energy.mu(-850.0);
    anatomy.add_heartbeat(view, 0.0, 0.0, 0.5 * m.heart_period_s, delta, beat);  // peak systole
    double lo = 0.0;
    int touched = 0;
    for (float v : beat.px) lo = std::min(lo, double(v)), touched += v < 0.0f;
    EXPECT_LT(lo, -0.5 * delta * m.heart_amplitude_mm);
    // Grazing rays lose most: 2·sqrt(2·shrink·a²/b) along the longest axis a across the shortest b.
    const glm::dvec3 r = heart_radii_mm();
    const double longest = std::max({r.x, r.y, r.z}), shortest = std::min({r.x, r.y, r.z});
    EXPECT_GT(lo, -delta * 2.0 * std::sqrt(2.0 * m.heart_amplitude_mm * longest * longest / shortest) * 1.05);
    EXPECT_LT(touched, int(beat.px.size()) / 2);
    ImageF rest_beat(view.cols, view.rows, 0.0f);
    anatomy.add_heartbeat(view, 0.0, 0.0, 0.0, delta, rest_beat);  // end-diastole: the CT's heart
    for (float v : rest_beat.px) ASSERT_EQ(v, 0.0f);
}

TEST(SimTumorChange, VolumeAndShapeChangeAsAsked) {
    const Tumor planned = make_tumor({-75, 35, -25}, 25.0, 30.0, 3);
    for (double factor : {0.85, 1.0, 1.15}) {
        const Tumor t = changed_tumor(planned, factor, 0.06, 3);
        EXPECT_NEAR(t.volume_mm3 / planned.volume_mm3, factor, 0.01 * factor);
        EXPECT_LT(glm::length(t.centroid_mm - planned.centroid_mm), 3.0);
        // Reshaped, not only scaled: the lobes' radii ratios change.
        double lo = 1e30, hi = 0.0;
        for (std::size_t i = 0; i < t.spheres.size(); ++i) {
            const double r = t.spheres[i].radius_mm / planned.spheres[i].radius_mm;
            lo = std::min(lo, r), hi = std::max(hi, r);
        }
        EXPECT_GT(hi / lo, 1.02);
    }
}
