#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <gtest/gtest.h>

#include <cstdio>

#include "core/errors.h"
#include "gl/gl_phantom.h"
#include "gl/gl_test_env.h"
#include "renderer/gl_drr.h"

using namespace lt;

namespace {

struct Fixture {
    GlContext& ctx = test::gl();  // first: the GL objects below need a current context
    MuVolume vol = test::phantom_volume();
    CbctGeometry geo = test::small_geometry();
    GlVolume gvol{vol};
    GlDrr drr{ctx};
};

Fixture& fx() {
    static Fixture f;
    return f;
}

}  // namespace

// Same rule, same step: GL and CPU trilinear differ only by float rounding.
TEST(GlDrr, RaymarchMatchesCpuTrilinear) {
    Fixture& f = fx();
    for (double step : {1.0, 0.5, 1.7}) {
        for (double angle : {0.0, 30.0, 45.0, 90.0, 135.0, 212.5}) {
            const ViewGeometry view = ViewGeometry::make(f.geo, angle, glm::dvec2(3.2, -2.4));
            DrrOptions o;
            o.method = DrrMethod::Trilinear;
            o.step_vox = step;
            const ImageF cpu = render_drr_cpu(f.vol, view, o);
            GlRaymarchOptions go;
            go.step_vox = step;
            const ImageF gpu = f.drr.raymarch(f.gvol, view, go);
            ASSERT_EQ(gpu.width, cpu.width);
            const test::RelErr e = test::compare(gpu, cpu);
            if (!(e.ref_rms > 0.1)) ADD_FAILURE() << "phantom not in view: rms " << e.ref_rms;
            if (!(e.rel_rms <= 1e-3)) ADD_FAILURE() << "angle " << angle << " step " << step << ": rel RMS " << e.rel_rms;
            if (angle == 45.0) std::printf("[ GL ] raymarch vs CPU trilinear, step %.1f: rel RMS %.2e, max |d| %.2e\n", step, e.rel_rms, e.max_abs);
        }
    }
}

// Same Siddon/Jacobs rule on the GPU in float: agreement to float rounding, including the
// axis-aligned views where rays run along voxel planes.
TEST(GlDrr, ExactMatchesCpuExact) {
    Fixture& f = fx();
    for (double angle : {0.0, 45.0, 90.0, 135.0, 180.0, 17.0, 301.0}) {
        const ViewGeometry view = ViewGeometry::make(f.geo, angle, glm::dvec2(0.8, 1.6));
        const ImageF cpu = render_drr_cpu(f.vol, view, DrrOptions{});
        const test::RelErr e = test::compare(f.drr.exact(f.gvol, view), cpu);
        if (!(e.rel_rms <= 1e-3)) ADD_FAILURE() << "angle " << angle << ": rel RMS " << e.rel_rms << ", max |d| " << e.max_abs;
        if (angle == 45.0 || angle == 90.0)
            std::printf("[ GL ] exact vs CPU exact at %.0f deg: rel RMS %.2e, max |d| %.2e\n", angle, e.rel_rms, e.max_abs);
    }
    const ViewGeometry view = ViewGeometry::make(f.geo, 33.0);
    const RectI r{10, 70, 64, 20};
    DrrOptions o;
    o.roi = r;
    const test::RelErr er = test::compare(f.drr.exact(f.gvol, view, r), render_drr_cpu(f.vol, view, o));
    if (!(er.rel_rms <= 1e-3)) ADD_FAILURE() << "exact ROI: rel RMS " << er.rel_rms;
}

TEST(GlDrr, RaymarchRoiEqualsSamePixelsOfFullRender) {
    Fixture& f = fx();
    const ViewGeometry view = ViewGeometry::make(f.geo, 71.0);
    const ImageF full = f.drr.raymarch(f.gvol, view);
    GlRaymarchOptions go;
    go.roi = RectI{37, 20, 41, 66};
    const ImageF roi = f.drr.raymarch(f.gvol, view, go);
    ASSERT_EQ(roi.width, 41);
    ASSERT_EQ(roi.height, 66);
    double worst = 0.0;
    for (int y = 0; y < roi.height; ++y)
        for (int x = 0; x < roi.width; ++x) {
            const double d = std::abs(double(roi.at(x, y)) - full.at(x + 37, y + 20));
            if (!(d <= worst)) worst = d;
        }
    if (!(worst < 1e-4)) ADD_FAILURE() << "ROI differs from the full render by " << worst;
    go.roi = RectI{100, 100, 40, 10};  // leaves the 128-wide detector
    EXPECT_THROW(f.drr.raymarch(f.gvol, view, go), UsageError);
}

// A uniform box aligned with the grid: every ray's integral is mu x chord, for both passes.
TEST(GlDrr, UniformBoxGivesMuTimesChord) {
    GlContext& ctx = test::gl();
    GridGeometry g;
    g.size = {20, 24, 16};
    g.spacing_mm = glm::dvec3(3.0, 2.5, 4.0);
    g.origin_mm = -0.5 * glm::dvec3(19 * 3.0, 23 * 2.5, 15 * 4.0);
    VolumeF mu(g, 0.02f);
    const MuVolume vol = make_mu_volume(std::move(mu));
    GlVolume gv(vol);
    GlDrr drr(ctx);
    const CbctGeometry geo = test::small_geometry(64, 64);
    for (double angle : {0.0, 90.0, 180.0, 270.0}) {
        const ViewGeometry view = ViewGeometry::make(geo, angle);
        DrrOptions o;  // exact: mu x chord to double precision
        const ImageF ref = render_drr_cpu(vol, view, o);
        const test::RelErr em = test::compare(drr.raymarch(gv, view), ref);
        if (!(em.rel_rms < 1e-5)) ADD_FAILURE() << "ray march, angle " << angle << ": rel RMS " << em.rel_rms;
        const test::RelErr ee = test::compare(drr.exact(gv, view), ref);
        if (!(ee.rel_rms < 1e-5)) ADD_FAILURE() << "exact, angle " << angle << ": rel RMS " << ee.rel_rms;
        // Axis-aligned views: the slice set is parallel to the face, planes at voxel centres.
        const test::RelErr es = test::compare(drr.slices(gv, view), ref);
        if (!(es.rel_rms < 2e-2)) ADD_FAILURE() << "slices, angle " << angle << ": rel RMS " << es.rel_rms;
    }
}

// Two-directional slices against the exact CPU DRR at the region borders and around them.
TEST(GlDrr, SlicesCloseToExactAtRegionBorders) {
    Fixture& f = fx();
    double worst = 0.0;
    for (double base : {0.0, 45.0, 90.0, 135.0}) {
        for (double delta : {-0.5, 0.0, 0.5}) {
            const double angle = base + delta;
            const ViewGeometry view = ViewGeometry::make(f.geo, angle);
            const ImageF ref = render_drr_cpu(f.vol, view, DrrOptions{});
            const test::RelErr es = test::compare(f.drr.slices(f.gvol, view), ref);
            if (!(es.rel_rms < 0.03)) ADD_FAILURE() << "slices at " << angle << " deg: rel RMS " << es.rel_rms;
            if (!(es.rel_rms <= worst)) worst = es.rel_rms;
            if (delta == 0.0) {
                const test::RelErr er = test::compare(f.drr.raymarch(f.gvol, view), ref);
                std::printf("[ GL ] %5.1f deg vs CPU exact: slices rel RMS %.2e, raymarch(step 1) rel RMS %.2e\n", angle,
                            es.rel_rms, er.rel_rms);
            }
        }
    }
    std::printf("[ GL ] slices vs CPU exact, worst over 0/45/90/135 +-0.5 deg: rel RMS %.2e\n", worst);
}

TEST(GlDrr, SlicesRoiEqualsSamePixelsOfFullRender) {
    Fixture& f = fx();
    const ViewGeometry view = ViewGeometry::make(f.geo, 44.0);
    const ImageF full = f.drr.slices(f.gvol, view);
    const RectI r{50, 12, 30, 70};
    const ImageF roi = f.drr.slices(f.gvol, view, r);
    double worst = 0.0;
    for (int y = 0; y < r.h; ++y)
        for (int x = 0; x < r.w; ++x) {
            const double d = std::abs(double(roi.at(x, y)) - full.at(x + r.x, y + r.y));
            if (!(d <= worst)) worst = d;
        }
    if (!(worst < 1e-3)) ADD_FAILURE() << "slice ROI differs from the full render by " << worst;
}

TEST(GlDrr, RenderDispatchesLikeTheCpuMethods) {
    Fixture& f = fx();
    const ViewGeometry view = ViewGeometry::make(f.geo, 250.0);
    for (DrrMethod m : {DrrMethod::Exact, DrrMethod::Trilinear}) {
        DrrOptions o;
        o.method = m;
        o.step_vox = 0.8;
        o.roi = RectI{3, 40, 100, 31};
        const test::RelErr e = test::compare(f.drr.render(f.gvol, view, o), render_drr_cpu(f.vol, view, o));
        if (!(e.rel_rms <= 1e-3)) ADD_FAILURE() << "method " << int(m) << ": rel RMS " << e.rel_rms;
    }
}

TEST(GlDrr, RefusesWhatItCannotRender) {
    test::gl();
    // A volume longer than the largest 3D texture: a clear GlError, not a GL error later.
    int max_size = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max_size);
    ASSERT_GT(max_size, 0);
    GridGeometry g;
    g.size = {1, 1, max_size + 1};
    VolumeF mu(g, 0.01f);
    EXPECT_THROW(GlVolume{make_mu_volume(std::move(mu))}, GlError);
    // Slices need the orbit axis along k.
    GridGeometry t;
    t.size = {8, 8, 8};
    t.direction = glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1), glm::dvec3(0, -1, 0));  // k along -y
    VolumeF tilted(t, 0.01f);
    GlVolume tv(make_mu_volume(std::move(tilted)));
    EXPECT_THROW(fx().drr.slices(tv, ViewGeometry::make(fx().geo, 10.0)), UsageError);
}

// The paper's split (plane through a volume edge) against ours (balanced), over the orbit:
// against the exact DRR (what matters) and against a fine trilinear march of the same
// interpolant (which isolates the slices' own sampling error from the interpolation).
TEST(GlDrr, SliceSplitsComparedOverTheOrbit) {
    Fixture& f = fx();
    double worst[2] = {0.0, 0.0}, worst_fine[2] = {0.0, 0.0};
    DrrOptions fine;
    fine.method = DrrMethod::Trilinear;
    fine.step_vox = 0.25;
    for (double angle : {0.0, 3.0, 10.0, 22.5, 35.0, 44.5, 45.0, 45.5, 60.0, 80.0, 90.0, 100.0, 134.5, 135.0, 170.0}) {
        const ViewGeometry view = ViewGeometry::make(f.geo, angle);
        const ImageF ref = render_drr_cpu(f.vol, view, DrrOptions{}), ref_fine = render_drr_cpu(f.vol, view, fine);
        double e[2], ef[2];
        for (int k = 0; k < 2; ++k) {
            const ImageF img = f.drr.slices(f.gvol, view, {}, k == 0 ? SliceSplit::Balanced : SliceSplit::VolumeEdge);
            e[k] = test::compare(img, ref).rel_rms;
            ef[k] = test::compare(img, ref_fine).rel_rms;
            if (!(e[k] <= worst[k])) worst[k] = e[k];
            if (!(ef[k] <= worst_fine[k])) worst_fine[k] = ef[k];
            if (!(e[k] < 0.03)) ADD_FAILURE() << (k ? "volume-edge" : "balanced") << " split at " << angle << ": rel RMS " << e[k];
        }
        // The sampling error proper: half a percent at worst (45 deg), and the balanced split
        // never worse than the paper's.
        if (!(ef[0] < 1e-2)) ADD_FAILURE() << "balanced split at " << angle << ": rel RMS vs fine trilinear " << ef[0];
        if (!(ef[0] <= ef[1] * 1.001 + 1e-7)) ADD_FAILURE() << "balanced split worse than the volume-edge one at " << angle;
        std::printf("[ GL ] slices at %5.1f deg, rel RMS vs exact | vs fine trilinear: balanced %.2e | %.2e, volume edge %.2e | %.2e\n",
                    angle, e[0], ef[0], e[1], ef[1]);
    }
    std::printf("[ GL ] slices, worst over the orbit vs exact | vs fine trilinear: balanced %.2e | %.2e, volume edge %.2e | %.2e\n",
                worst[0], worst_fine[0], worst[1], worst_fine[1]);
}
