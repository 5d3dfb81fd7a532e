// The GL backend inside the real tracker, against the CPU backend on the small synthetic preset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <unistd.h>

#include "gl/gl_test_env.h"
#include "io/geometry_json.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "sim/acquisition.h"
#include "support/test_support.h"
#include "tracking/cpu_backend.h"
#include "tracking/gl_backend.h"
#include "tracking/tracker.h"

using namespace lt;

namespace {

struct SmallCase {
    CbctGeometry geometry;
    Scene scene;
};

SmallCase& small_case() {
    static SmallCase c = [] {
        // One folder per process: ctest runs the tests of this file in parallel processes.
        const std::string dir = test::scratch_dir("gl_track_small_" + std::to_string(getpid()));
        sim::run_synth(sim::preset_config("small"), dir);
        SmallCase s;
        s.geometry = read_geometry_json(dir + "/geometry.json");
        const VolumeF ct = read_ct_hu(dir + "/ct.mha");
        s.scene = make_scene(ct, read_label(dir + "/tumor.mha", ct.grid));
        return s;
    }();
    return c;
}

// How far apart two backends put projection i's tumour (px); NaN when neither has a position, and a
// failure when only one has.
double position_difference(const TrackResult& a, const TrackResult& b, std::size_t i, const char* which) {
    if (std::isnan(a.u_px) != std::isnan(b.u_px)) {
        ADD_FAILURE() << "projection " << i << ": found by one " << which << " only";
        return NAN;
    }
    return std::isnan(a.u_px) ? NAN : std::hypot(a.u_px - b.u_px, a.v_px - b.v_px);
}

}  // namespace

TEST(GlBackend, DrrAndSearchAgreeWithCpuBackend) {
    SmallCase& c = small_case();
    CpuBackendOptions co;
    co.drr.method = DrrMethod::Trilinear;
    CpuBackend cpu(c.scene, co);
    GlBackendOptions go;
    go.drr_method = DrrMethod::Trilinear;
    auto gl = make_gl_backend(c.scene, test::gl(), go);
    auto gl_exact = make_gl_backend(c.scene, test::gl());
    EXPECT_NE(gl->name().find("gl"), std::string::npos);
    const ViewGeometry view = ViewGeometry::make(c.geometry, std::size_t(7));
    const RectI roi{20, 30, 70, 50};
    for (DrrMode m : {DrrMode::Full, DrrMode::TumorFree, DrrMode::TumorOnly, DrrMode::Breathing}) {
        const ImageF a = gl->render_drr_image(m, view, roi), b = cpu.render_drr_image(m, view, roi);
        ASSERT_EQ(a.width, b.width);
        double d2 = 0.0, b2 = 0.0;
        for (std::size_t i = 0; i < b.px.size(); ++i) {
            d2 += (double(a.px[i]) - b.px[i]) * (double(a.px[i]) - b.px[i]);
            b2 += double(b.px[i]) * b.px[i];
        }
        if (!(b2 > 0.0 && std::sqrt(d2 / b2) <= 1e-3)) ADD_FAILURE() << "mode " << int(m) << ": rel RMS " << std::sqrt(d2 / b2);
        CpuBackend cpu_exact(c.scene, CpuBackendOptions{});
        const ImageF ge = gl_exact->render_drr_image(m, view, roi), ce = cpu_exact.render_drr_image(m, view, roi);
        double e2 = 0.0, c2 = 0.0;
        for (std::size_t i = 0; i < ce.px.size(); ++i) {
            e2 += (double(ge.px[i]) - ce.px[i]) * (double(ge.px[i]) - ce.px[i]);
            c2 += double(ce.px[i]) * ce.px[i];
        }
        if (!(c2 > 0.0 && std::sqrt(e2 / c2) <= 1e-3)) ADD_FAILURE() << "exact, mode " << int(m) << ": rel RMS " << std::sqrt(e2 / c2);
    }
    const ImageF proj = load_projection(c.geometry, 7);
    const ImageF templ = cpu.render_drr_image(DrrMode::TumorFree, view, roi);
    ImageF mc, mg;
    const NccPeak pc = cpu.search_images(templ, proj, RectI{}, 4.0, &mc), pg = gl->search_images(templ, proj, RectI{}, 4.0, &mg);
    ASSERT_EQ(mg.width, mc.width);
    ASSERT_EQ(mg.height, mc.height);
    double worst = 0.0;
    for (std::size_t i = 0; i < mc.px.size(); ++i) worst = std::max(worst, std::abs(double(mg.px[i]) - mc.px[i]));
    if (!(worst <= 1e-4)) ADD_FAILURE() << "NCC map |GL - CPU| up to " << worst;
    EXPECT_EQ(pg.x, pc.x);
    EXPECT_EQ(pg.y, pc.y);
    if (!(glm::length(pg.subpixel - pc.subpixel) < 0.01)) ADD_FAILURE() << "sub-pixel peaks differ";
}

TEST(GlBackend, TrackedPositionsWithinQuarterPixelOfCpu) {
    SmallCase& c = small_case();
    CpuBackendOptions co;
    co.drr.method = DrrMethod::Trilinear;  // like for like: the GL ray march is the trilinear rule
    CpuBackend cpu(c.scene, co);
    CpuBackend cpu_exact(c.scene, CpuBackendOptions{});
    GlBackendOptions go;
    go.drr_method = DrrMethod::Trilinear;
    auto gl = make_gl_backend(c.scene, test::gl(), go);
    auto gl_exact = make_gl_backend(c.scene, test::gl());  // the default: exact, as the CPU's
    Tracker tc(cpu, c.scene, c.geometry), tg(*gl, c.scene, c.geometry), te(cpu_exact, c.scene, c.geometry),
        tge(*gl_exact, c.scene, c.geometry);
    double worst = 0.0, worst_exact = 0.0, worst_cross = 0.0;
    int both_found = 0, status_diff = 0;
    for (std::size_t i = 0; i < c.geometry.projections.size(); ++i) {
        const ImageF proj = load_projection(c.geometry, i);
        const TrackResult a = tc.track(i, proj), b = tg.track(i, proj), e = te.track(i, proj), ge = tge.track(i, proj);
        if (a.status != b.status || e.status != ge.status) ++status_diff;
        const double de = position_difference(e, ge, i, "exact backend");
        if (!std::isnan(de)) {
            worst_exact = std::max(worst_exact, de);
            if (!(de <= 0.25)) ADD_FAILURE() << "projection " << i << ": GL exact and CPU exact differ by " << de << " px";
        }
        const double d = position_difference(a, b, i, "backend");
        if (std::isnan(d)) continue;
        ++both_found;
        if (!(d <= worst)) worst = d;
        if (!std::isnan(e.u_px)) worst_cross = std::max(worst_cross, std::hypot(e.u_px - b.u_px, e.v_px - b.v_px));
        if (!(d <= 0.25)) ADD_FAILURE() << "projection " << i << ": GL and CPU differ by " << d << " px";
    }
    std::printf("[ GL ] small preset, %d projections: max |GL - CPU| %.3g px (trilinear), %.3g px (exact); "
                "trilinear vs exact DRR changes tracking by up to %.3g px; status differs on %d\n",
                both_found, worst, worst_exact, worst_cross, status_diff);
    EXPECT_GT(both_found, int(c.geometry.projections.size()) / 2);
    EXPECT_EQ(status_diff, 0);
}

// Window scale 4: the matching window is larger than the tumour's neighbourhood, whose own anatomy
// shift (TrackerOptions::local_anatomy, a search of the region's DRR) the GL backend computes as the CPU's.
TEST(GlBackend, TheNeighbourhoodsAnatomyShiftAgreesWithCpu) {
    SmallCase& c = small_case();
    CpuBackend cpu(c.scene, CpuBackendOptions{});
    auto gl = make_gl_backend(c.scene, test::gl());
    TrackerOptions o;
    o.window_scale = 4.0;
    Tracker tc(cpu, c.scene, c.geometry, o), tg(*gl, c.scene, c.geometry, o);
    int larger = 0, both_found = 0;
    for (std::size_t i = 0; i < c.geometry.projections.size(); ++i) {
        const ImageF proj = load_projection(c.geometry, i);
        const TrackResult a = tc.track(i, proj), b = tg.track(i, proj);
        larger += a.first.w > a.tumor_box.w + 2 * a.motion_room_px[0] + 2;
        EXPECT_EQ(a.status, b.status) << "projection " << i;
        const double d = position_difference(a, b, i, "backend");
        if (std::isnan(d)) continue;
        ++both_found;
        if (!(d <= 0.25)) ADD_FAILURE() << "projection " << i << ": GL and CPU differ by " << d << " px";
        const double ds = glm::length(a.anatomy_shift_px - b.anatomy_shift_px);
        if (!(ds <= 0.25)) ADD_FAILURE() << "projection " << i << ": anatomy shifts differ by " << ds << " px";
    }
    EXPECT_GT(larger, int(c.geometry.projections.size()) / 2) << "the window is not larger than the neighbourhood";
    EXPECT_GT(both_found, int(c.geometry.projections.size()) / 2);
}
