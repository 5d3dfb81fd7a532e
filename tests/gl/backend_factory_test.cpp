// One backend factory: the choice a command parsed makes the backend it names, both backends
// render the same DRR for the same method, and what a backend cannot do is refused up front.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "gl/gl_phantom.h"
#include "gl/gl_test_env.h"
#include "renderer/drr_cpu.h"
#include "tracking/backend_factory.h"

namespace lt {
namespace {

Scene phantom_scene() {
    Scene s;
    s.full = test::phantom_volume(32, 4.0);
    s.tumor_free = s.full;
    s.tumor_only = s.full;
    return s;
}

TEST(BackendFactory, TheChoiceNamesTheBackendAndBothRenderTheSameDrr) {
    const Scene scene = phantom_scene();
    const ViewGeometry view = ViewGeometry::make(test::small_geometry(48, 40), 30.0);
    const RectI roi{8, 6, 30, 24};
    for (DrrMethod m : {DrrMethod::Exact, DrrMethod::Trilinear}) {
        SCOPED_TRACE(to_string(m));
        BackendChoice c;
        c.drr_method = m;
        const auto cpu = make_backend(scene, c);
        c.kind = BackendKind::Gl;
        const auto gl = make_backend(scene, c, &test::gl());
        EXPECT_EQ(cpu->name(), "cpu");
        EXPECT_EQ(gl->name().rfind("gl", 0), 0u) << gl->name();
        const ImageF a = cpu->render_drr_image(DrrMode::Full, view, roi);
        const ImageF b = gl->render_drr_image(DrrMode::Full, view, roi);
        ASSERT_EQ(a.width, roi.w);
        ASSERT_EQ(b.width, roi.w);
        // The CPU backend's DRR is the CPU reference itself, for the method chosen.
        DrrOptions o;
        o.method = m;
        o.roi = roi;
        const ImageF ref = render_drr_cpu(scene.full, view, o);
        double max_diff = 0.0, max_ref = 0.0;
        for (std::size_t k = 0; k < a.px.size(); ++k) {
            EXPECT_EQ(a.px[k], ref.px[k]);
            max_diff = std::max(max_diff, double(std::abs(a.px[k] - b.px[k])));
            max_ref = std::max(max_ref, double(ref.px[k]));
        }
        EXPECT_TRUE(max_ref > 0.5) << "the view sees the phantom: " << max_ref;
        EXPECT_TRUE(max_diff < 1e-3 * max_ref) << max_diff;
    }
}

TEST(BackendFactory, SlicesAreAGlPassOnly) {
    const Scene scene = phantom_scene();
    BackendChoice c;
    c.drr_method = DrrMethod::Slices;
    EXPECT_THROW(make_backend(scene, c), UsageError);
    DrrOptions o;
    o.method = DrrMethod::Slices;
    EXPECT_THROW(render_drr_cpu(scene.full, ViewGeometry::make(test::small_geometry(16, 16), 0.0), o), UsageError);
    c.kind = BackendKind::Gl;
    EXPECT_NO_THROW(make_backend(scene, c, &test::gl()));
}

TEST(BackendFactory, AStepOutOfRangeIsRefused) {
    const Scene scene = phantom_scene();
    BackendChoice c;
    c.drr_method = DrrMethod::Trilinear;
    c.step_vox = 0.0;
    c.kind = BackendKind::Gl;
    EXPECT_THROW(make_backend(scene, c, &test::gl()), UsageError);
}

// --ncc on GL picks a GlNccStrategy; each, made through the factory, finds the CPU backend's
// peak on a DRR (the template cut from it at a known place) with the same CC.
TEST(BackendFactory, EveryGlNccStrategySearchesLikeTheCpuBackend) {
    const Scene scene = phantom_scene();
    const ViewGeometry view = ViewGeometry::make(test::small_geometry(48, 40), 30.0);
    BackendChoice c;
    const auto cpu = make_backend(scene, c);
    const ImageF target = cpu->render_drr_image(DrrMode::Full, view, RectI{0, 0, 48, 40});
    ImageF templ(9, 7);
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 9; ++x) templ.at(x, y) = target.at(20 + x, 15 + y);
    const NccPeak ref = cpu->search_images(templ, target, RectI{}, 2.0);
    ASSERT_TRUE(ref.valid);
    EXPECT_EQ(ref.x, 20);
    EXPECT_EQ(ref.y, 15);
    c.kind = BackendKind::Gl;
    for (const char* name : {"direct", "tiled", "blend", "fft"}) {
        SCOPED_TRACE(name);
        c.gl_ncc = parse_gl_ncc_strategy(name);
        const auto gl = make_backend(scene, c, &test::gl());
        const NccPeak pk = gl->search_images(templ, target, RectI{}, 2.0);
        ASSERT_TRUE(pk.valid);
        EXPECT_EQ(pk.x, ref.x);
        EXPECT_EQ(pk.y, ref.y);
        EXPECT_TRUE(std::abs(pk.cc - ref.cc) < 1e-4) << pk.cc << " vs " << ref.cc;
    }
}

}  // namespace
}  // namespace lt
