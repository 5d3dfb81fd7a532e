// The workstation's 3D motion panel: traces from the trusted rows with breaks at excluded
// frames, the acquisition order when the scan has no times, and its drawing (no line across a
// gap, the cursor, a click picking a row).
#include <gtest/gtest.h>

#include <cmath>

#include "app/motion3d_panel.h"

namespace lt {
namespace {

constexpr int kN = 200;

CbctGeometry geometry(bool times) {
    CbctGeometry g;
    g.detector = DetectorSpec{256, 256, 0.8, 0.8};
    g.isocenter_mm = glm::dvec3(-70.0, 30.0, -20.0);
    for (int i = 0; i < kN; ++i) {
        ProjectionEntry p;
        p.file = "p.mha";
        p.index_in_file = i;
        p.angle_deg = 90.0 - 360.0 * i / kN;  // decreasing, wrapping past 0 to -270
        p.time_s = times ? 0.18 * i : 0.0;
        g.projections.push_back(p);
    }
    return g;
}

glm::dvec3 path(double t) {
    const double ph = 2.0 * M_PI * t / 4.0;
    return glm::dvec3(-70.0 + 0.8 * std::sin(ph), 30.0 - 2.0 * std::cos(ph), -20.0 + 5.0 * std::cos(ph));
}

// Rows projected exactly from the path; rows 50 (weak), 51 (no_tumor) and 120 (lost) are not trusted.
SeriesData series(bool times, std::vector<GroundTruthRow>& truth) {
    const CbctGeometry g = geometry(times);
    std::vector<TrackRow> rows;
    truth.clear();
    for (int i = 0; i < kN; ++i) {
        const glm::dvec3 x = path(0.18 * i);
        glm::dvec2 cr;
        EXPECT_TRUE(ViewGeometry::make(g, std::size_t(i)).project(x, cr));
        TrackRow r;
        r.index = i;
        r.angle_deg = g.projections[std::size_t(i)].angle_deg;
        r.u_px = cr.x, r.v_px = cr.y;
        r.status = i == 50 ? "weak" : i == 51 ? "no_tumor" : i == 120 ? "lost" : i == 7 ? "recovered" : "ok";
        rows.push_back(r);
        GroundTruthRow t;
        t.index = i, t.angle_deg = r.angle_deg, t.time_s = g.projections[std::size_t(i)].time_s;
        t.u_px = cr.x, t.v_px = cr.y, t.tumor_mm = x;
        truth.push_back(t);
    }
    return SeriesData(g, rows, truth, 2.0);
}

int nan_count(const std::vector<double>& v) {
    int n = 0;
    for (double x : v) n += std::isnan(x);
    return n;
}

TEST(Motion3dPanel, TracesBreakAtExcludedFramesAndFollowTheTruth) {
    std::vector<GroundTruthRow> truth;
    const SeriesData d = series(true, truth);
    const Motion3dTraces t = build_motion3d_traces(d, truth);
    ASSERT_TRUE(t.result.ok()) << t.result.message;
    EXPECT_EQ(t.result.frames_used, std::size_t(kN - 3));
    EXPECT_TRUE(t.have_truth);
    EXPECT_EQ(t.x_label, "time (s)");
    // Two gaps (after 49 and after 119): two NaN separators, in x and in every axis.
    EXPECT_EQ(nan_count(t.x), 2);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(nan_count(t.y[a]), 2);
    EXPECT_EQ(t.x.size(), std::size_t(kN - 3 + 2));
    EXPECT_EQ(nan_count(t.truth_x), 0);  // the truth knows every frame
    // Exact positions: the estimate is within a millimetre of the truth on every axis.
    for (std::size_t i = 0; i < t.result.trajectory.size(); ++i) {
        const Motion3dPoint& p = t.result.trajectory[i];
        const glm::dvec3 e = p.position_mm - path(0.18 * double(p.projection));
        EXPECT_TRUE(std::abs(e.x) < 1.0 && std::abs(e.y) < 1.0 && std::abs(e.z) < 1.0) << p.projection << ": " << e.x << " " << e.y << " " << e.z;
    }
    EXPECT_TRUE(std::abs(t.x_min - 0.0) < 1e-9 && std::abs(t.x_max - 0.18 * (kN - 1)) < 1e-9) << t.x_min << " " << t.x_max;
}

TEST(Motion3dPanel, WithoutTimesTheXAxisIsTheAcquisitionOrder) {
    std::vector<GroundTruthRow> truth;
    const SeriesData d = series(false, truth);
    const Motion3dTraces t = build_motion3d_traces(d, {});
    EXPECT_FALSE(t.result.time_ordered);
    EXPECT_FALSE(t.have_truth);
    EXPECT_NE(t.x_label.find("acquisition order"), std::string::npos);
    EXPECT_EQ(t.x.front(), 0.0);
    EXPECT_EQ(t.x.back(), double(kN - 1));
    EXPECT_EQ(t.row_x[60], 60.0);
}

TEST(Motion3dPanel, DrawsNoLineAcrossAGapAndAClickPicksARow) {
    std::vector<GroundTruthRow> truth;
    const SeriesData d = series(true, truth);
    Motion3dPanel panel(truth);
    ui::Context ui;
    const ui::Rect area{0, 0, 900, 480};
    ui.begin_frame(900, 480);
    EXPECT_FALSE(panel.draw(ui, area, d, 100).has_value());
    ui.end_frame();
    const ui::Rect plot = ui.last_plot_area();
    ASSERT_GT(plot.w, 100);
    const double px_per_s = double(plot.w - 1) / (0.18 * (kN - 1));
    int blue = 0, cursors = 0;
    for (const ui::Command& c : ui.commands().commands) {
        if (c.type == ui::CommandType::Line && c.color.r == 120 && c.color.g == 180 && c.color.b == 255) {
            ++blue;
            // One segment joins neighbours 0.18 s apart; across a gap it would span >= 0.54 s.
            EXPECT_LT(std::abs(c.x1 - c.x0), 0.36 * px_per_s + 1.5) << c.x0 << " -> " << c.x1;
        }
        if (c.type == ui::CommandType::Rect && c.color.a == 200 && c.rect.h == plot.h) ++cursors;
    }
    EXPECT_GT(blue, 3 * 150);
    EXPECT_EQ(cursors, 3);  // the current projection on each of the three plots
    // Press inside the last plot at the x of row 150, then release: that row is picked.
    const int x = plot.x + int(std::lround(0.18 * 150 * px_per_s));
    ui.input_mouse_move(x, plot.y + plot.h / 2);
    ui.input_mouse_button(true);
    ui.begin_frame(900, 480);
    const auto picked = panel.draw(ui, area, d, 100);
    ui.end_frame();
    ASSERT_TRUE(picked.has_value());
    EXPECT_NEAR(double(*picked), 150.0, 1.0);
}

TEST(Motion3dPanel, AsASidePanelSectionItDrawsThePlotsUnderItsSwitch) {
    std::vector<GroundTruthRow> truth;
    const SeriesData d = series(true, truth);
    const auto section = motion3d_panel_section(truth);
    ui::Context ui;
    ui.begin_frame(380, 600);
    ui.begin_panel(ui::Rect{0, 0, 380, 600});
    section(ui, d, 10);
    ui.end_panel();
    ui.end_frame();
    int cursors = 0, switch_label = 0;
    for (const ui::Command& c : ui.commands().commands) {
        if (c.type == ui::CommandType::Rect && c.color.a == 200 && c.color.r == 255) ++cursors;
        if (c.type == ui::CommandType::Text && ui.commands().text_of(c).find("3D motion") != std::string_view::npos)
            ++switch_label;
    }
    EXPECT_EQ(cursors, 3);
    EXPECT_EQ(switch_label, 1);
}

}  // namespace
}  // namespace lt
