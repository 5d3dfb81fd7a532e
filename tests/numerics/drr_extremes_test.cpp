// DRR at the numerical extremes: HU range ends through an int16 CT, a source inside the
// volume, a 2048^2 detector within bounded memory, and single-slice anisotropic volumes on
// the GL passes at exactly 0/45/90/135/180 degrees. Oracles: closed-form chords in double.
// (Cardinal/diagonal angles, rays along voxel planes and grazing rays on the CPU passes are
// covered in tests/renderer/drr_exact_test.cpp; GL region borders in tests/gl/gl_drr_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "io/metaimage.h"
#include "numerics/numerics_support.h"
#include "renderer/attenuation.h"
#include "renderer/drr_cpu.h"
#include "renderer/gl_context.h"
#include "renderer/gl_drr.h"
#include "support/test_support.h"
#include "tests/renderer/drr_test_util.h"

namespace lt {
namespace {

using test::centred_grid;
using test::chord_in_box;
using test::small_cbct;

constexpr double kAngles[] = {0.0, 45.0, 90.0, 135.0, 180.0};

// Worst relative error of every pixel against mu x chord through the world box [lo, hi].
double worst_vs_box(const ImageF& img, const ViewGeometry& view, const RectI& roi, double mu, glm::dvec3 lo,
                    glm::dvec3 hi, int* hits = nullptr) {
    double worst = 0.0;
    int n = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const double want = mu * chord_in_box(view.source_mm, view.pixel_to_world(roi.x + x, roi.y + y), lo, hi);
            n += want > 0.0;
            const double e = std::abs(img.at(x, y) - want) / std::max(want, 1e-3);
            if (!(e <= worst)) worst = e;
        }
    if (hits) *hits = n;
    return worst;
}

TEST(DrrExtremes, HuRangeEndsThroughInt16CtGiveMuTimesChord) {
    // -1024 (below air: clamped to mu 0) around a box of 3071 HU (the int16 CT maximum in
    // clinical use), anisotropic voxels, stored as MET_SHORT and read back.
    const GridGeometry grid = centred_grid({30, 26, 12}, {0.7, 1.1, 2.5}, {2.0, -1.0, 0.5});
    VolumeF hu(grid, -1024.0f);
    const std::array<int, 3> lo{6, 5, 3}, hi{21, 19, 8};
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) hu.at(i, j, k) = 3071.0f;
    const std::string dir = test::scratch_dir("numerics_hu_extremes");
    write_metaimage(dir + "/ct.mha", hu, MetaElementType::Short, true);
    const VolumeF back = read_ct_hu(dir + "/ct.mha");
    ASSERT_EQ(back.voxels, hu.voxels);  // both ends exact through int16

    EXPECT_EQ(hu_to_mu(-1024.0f), 0.0f);
    const double mu = 0.0193 * (1.0 + 3071.0 / 1000.0);
    if (!(std::abs(hu_to_mu(3071.0f) - mu) < 1e-7)) ADD_FAILURE() << hu_to_mu(3071.0f);
    const MuVolume vol = make_mu_volume(hu_volume_to_mu(back));
    EXPECT_EQ(vol.nz_min, lo);
    EXPECT_EQ(vol.nz_max, hi);
    const glm::dvec3 wlo = grid.index_to_world(glm::dvec3(lo[0], lo[1], lo[2]) - 0.5);
    const glm::dvec3 whi = grid.index_to_world(glm::dvec3(hi[0], hi[1], hi[2]) + 0.5);
    const CbctGeometry g = small_cbct(40, 32, 1.2, glm::dvec3(1.0, 0.0, 0.0));
    for (double a : kAngles) {
        const ViewGeometry view = ViewGeometry::make(g, a);
        int hits = 0;
        const double e = worst_vs_box(render_drr_cpu(vol, view), view, {}, mu, wlo, whi, &hits);
        if (!(e < 1e-5)) ADD_FAILURE() << "angle " << a << ": worst relative error " << e;
        EXPECT_GT(hits, 100);
    }
    // All -1024: nothing attenuates, the DRR is exactly zero.
    const MuVolume empty = make_mu_volume(hu_volume_to_mu(VolumeF(grid, -1024.0f)));
    EXPECT_TRUE(empty.empty());
    for (float v : render_drr_cpu(empty, ViewGeometry::make(g, 45.0)).px) ASSERT_EQ(v, 0.0f);
}

// A 100 mm cube of water-like mu around the isocentre, and a source 30 mm from it: inside.
struct SourceInside {
    MuVolume vol = make_mu_volume(VolumeF(centred_grid({50, 50, 50}, {2.0, 2.0, 2.0}), 0.02f));
    CbctGeometry g = [] {
        CbctGeometry c = small_cbct(32, 32, 1.0);
        c.sad_mm = 30.0;
        c.sid_mm = 60.0;
        return c;
    }();
};

bool refused(const std::function<void()>& fn, std::string* message) {
    try {
        fn();
    } catch (const UsageError& e) {
        *message = e.what();
        return true;
    } catch (const InputError& e) {
        *message = e.what();
        return true;
    }
    return false;
}

TEST(DrrExtremes, SourceInsideTheVolumeIsRefused) {
    // DESIGN.md "Precision and the extremes": a source inside the volume is refused (a ray
    // from inside has no entry point; its "DRR" is not a projection of the patient).
    const SourceInside s;
    const ViewGeometry view = ViewGeometry::make(s.g, 0.0);
    std::string msg;
    EXPECT_TRUE(refused([&] { render_drr_cpu(s.vol, view); }, &msg)) << "CPU exact rendered a DRR from inside the volume";
    DrrOptions tri;
    tri.method = DrrMethod::Trilinear;
    EXPECT_TRUE(refused([&] { render_drr_cpu(s.vol, view, tri); }, &msg)) << "CPU trilinear rendered from inside";
    // Just outside (source 2 mm beyond the cube's face) is fine.
    CbctGeometry ok = s.g;
    ok.sad_mm = 52.0;
    ok.sid_mm = 100.0;
    EXPECT_FALSE(refused([&] { render_drr_cpu(s.vol, ViewGeometry::make(ok, 0.0)); }, &msg)) << msg;
}

TEST(DrrExtremes, SourceInsideTheCtIsRefusedByTheDrrCommand) {
    const std::string dir = test::scratch_dir("numerics_source_inside");
    write_metaimage(dir + "/ct.mha", VolumeF(centred_grid({40, 40, 20}, {2.5, 2.5, 2.5}), 0.0f), MetaElementType::Short,
                    false);
    std::ofstream(dir + "/geometry.json")
        << R"({"format": "lungtrack-geometry", "version": 1, "sad_mm": 30.0, "sid_mm": 60.0,
 "detector": {"cols": 16, "rows": 16, "pixel_mm": [1.0, 1.0]}, "isocenter_mm": [0.0, 0.0, 0.0],
 "values": "line_integral", "projections": [{"file": "p.exr", "angle_deg": 0.0, "time_s": 0.0}]})";
    const auto r = test::run_lungtrack("drr --ct " + dir + "/ct.mha --geometry " + dir + "/geometry.json --out " + dir + "/out");
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out/drr_0000.exr"));
}

TEST(DrrExtremes, Detector2048SquaredInBoundedMemory) {
    // A 2048^2 detector (0.2 mm pixels): the full DRR needs its own 16 MiB and little more;
    // an ROI needs only its own pixels, never a detector-sized buffer.
    const GridGeometry grid = centred_grid({32, 32, 32}, {3.0, 3.0, 3.0});
    VolumeF v(grid, 0.0f);
    for (int k = 8; k < 24; ++k)
        for (int j = 8; j < 24; ++j)
            for (int i = 8; i < 24; ++i) v.at(i, j, k) = 0.019f;
    const MuVolume vol = make_mu_volume(std::move(v));
    const glm::dvec3 wlo = grid.index_to_world(glm::dvec3(7.5)), whi = grid.index_to_world(glm::dvec3(23.5));
    const CbctGeometry g = small_cbct(2048, 2048, 0.2);
    const ViewGeometry view = ViewGeometry::make(g, 45.0);
    const std::size_t image_bytes = std::size_t(2048) * 2048 * sizeof(float);

    const RectI roi{960, 1000, 128, 96};
    numerics::heap_reset_peak();
    const std::size_t base = numerics::heap_live_bytes();
    DrrOptions o;
    o.roi = roi;
    const ImageF part = render_drr_cpu(vol, view, o);
    const std::size_t roi_peak = numerics::heap_peak_bytes() - base;
    std::printf("[ numerics ] 2048^2 detector, 128x96 ROI: peak heap %.1f KiB (image %.1f KiB)\n", roi_peak / 1024.0,
                part.px.size() * 4 / 1024.0);
    EXPECT_LT(roi_peak, std::size_t(1) << 20) << "an ROI render allocated " << roi_peak << " bytes";
    int hits = 0;
    const double e_roi = worst_vs_box(part, view, roi, 0.019, wlo, whi, &hits);
    if (!(e_roi < 1e-5)) ADD_FAILURE() << "ROI worst relative error " << e_roi;
    EXPECT_GT(hits, 1000);

    numerics::heap_reset_peak();
    const std::size_t base2 = numerics::heap_live_bytes();
    const ImageF full = render_drr_cpu(vol, view);
    const std::size_t full_peak = numerics::heap_peak_bytes() - base2;
    std::printf("[ numerics ] 2048^2 detector, full DRR: peak heap %.2f MiB (image %.2f MiB)\n", full_peak / 1048576.0,
                image_bytes / 1048576.0);
    EXPECT_LT(full_peak, image_bytes + (std::size_t(2) << 20));
    // The ROI is the same pixels as the full render.
    for (int y = 0; y < roi.h; ++y)
        for (int x = 0; x < roi.w; ++x) ASSERT_EQ(part.at(x, y), full.at(roi.x + x, roi.y + y));
}

TEST(DrrExtremes, GlPassesOnASingleSliceAnisotropicVolume) {
    // One slice 3 mm thick, 1.5 x 0.8 mm in plane, uniform: every pass integrates mu x chord
    // through the slab's box (the ray march clamps to edge inside the box, so uniform is exact).
    const GridGeometry grid = centred_grid({24, 40, 1}, {1.5, 0.8, 3.0}, {0.5, -0.5, 0.0});
    const float mu = 0.03f;
    const MuVolume vol = make_mu_volume(VolumeF(grid, mu));
    const glm::dvec3 wlo = grid.index_to_world(glm::dvec3(-0.5)), whi = grid.index_to_world(glm::dvec3(23.5, 39.5, 0.5));
    const CbctGeometry g = small_cbct(48, 24, 0.5);
    GlContext& ctx = numerics::gl();
    GlVolume glv(vol);
    GlDrr drr(ctx);
    for (double a : kAngles) {
        const ViewGeometry view = ViewGeometry::make(g, a);
        int hits = 0;
        const double ec = worst_vs_box(render_drr_cpu(vol, view), view, {}, mu, wlo, whi, &hits);
        EXPECT_GT(hits, 50) << a;
        const double ee = worst_vs_box(drr.exact(glv, view), view, {}, mu, wlo, whi);
        const double er = worst_vs_box(drr.raymarch(glv, view, {}), view, {}, mu, wlo, whi);
        const ImageF sl = drr.slices(glv, view);
        // Slices: RMS against the chord (the paper's adjustment is approximate at slab edges).
        double d2 = 0.0, r2 = 0.0;
        for (int y = 0; y < sl.height; ++y)
            for (int x = 0; x < sl.width; ++x) {
                const double want = mu * chord_in_box(view.source_mm, view.pixel_to_world(x, y), wlo, whi);
                d2 += (sl.at(x, y) - want) * (sl.at(x, y) - want);
                r2 += want * want;
            }
        const double es = std::sqrt(d2 / r2);
        std::printf("[ numerics ] single slice, %5.1f deg: worst rel cpu %.1e, gl exact %.1e, ray march %.1e; slices rel RMS %.2e\n",
                    a, ec, ee, er, es);
        if (!(ec < 1e-5)) ADD_FAILURE() << a << " deg: CPU exact " << ec;
        if (!(ee < 1e-4)) ADD_FAILURE() << a << " deg: GL exact " << ee;
        if (!(er < 1e-4)) ADD_FAILURE() << a << " deg: GL ray march " << er;
        if (!(es < 5e-2)) ADD_FAILURE() << a << " deg: GL slices rel RMS " << es;
    }
    ctx.check("numerics single slice");
}

}  // namespace
}  // namespace lt
