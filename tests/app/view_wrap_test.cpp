// The workstation's trajectory plots on a scan from 90° down to −270°, written modulo 360 as
// some scanners do (90 .. 0, 350 .. 90): the axis runs with the scan, no line crosses the
// wrap, an untracked frame or a frame missing from track.csv, and a click finds the row.
#include <gtest/gtest.h>

#include <cmath>

#include "app/workstation.h"
#include "support/test_support.h"

namespace lt {
namespace {

constexpr int kFrames = 37;  // 90, 80, ..., -270 (10° steps)

TEST(ViewWrap, DecreasingWrappingScanPlotsWithoutFalseLines) {
    CbctGeometry g = test::stack_geometry(64, 48, kFrames, "p.mha");
    std::vector<TrackRow> rows;
    for (int k = 0; k < kFrames; ++k) {
        g.projections[std::size_t(k)].angle_deg = std::fmod(90.0 - 10.0 * k + 720.0, 360.0);
        if (k == 20) continue;  // not in track.csv
        TrackRow r;
        r.index = k;
        r.angle_deg = g.projections[std::size_t(k)].angle_deg;
        r.u_px = k == 30 ? NAN : 10.0 + k;  // u grows along the scan; frame 30 untracked
        r.v_px = k == 30 ? NAN : 20.0;
        r.status = k == 30 ? "lost" : "ok";
        r.first = RectI{10, 8, 30, 24};
        r.second = RectI{20, 16, 10, 8};
        rows.push_back(r);
    }
    const std::string dir = test::scratch_dir("view_wrap");
    Workstation ws(SeriesData(g, rows, {}, 2.0), dir + "/annotations.json", [](std::size_t) { return ImageF(64, 48); });
    ui::Context ui;
    ui.begin_frame(800, 600);
    ws.frame(ui, 0.0);
    ui.end_frame();
    const WorkstationLayout L = WorkstationLayout::compute(800, 600, 1, 64, 48);
    const ui::Color tracked{120, 180, 255, 255};
    int lines = 0;
    for (const ui::Command& c : ui.commands().commands) {
        if (c.type != ui::CommandType::Line || !(c.color == tracked)) continue;
        ++lines;
        // Each segment joins neighbouring frames: one 10° step to the right (the scan's
        // direction) and upwards (u grows), never a jump across the plot.
        EXPECT_GT(c.x1, c.x0) << c.x0 << " -> " << c.x1;
        EXPECT_LT(c.x1 - c.x0, L.plot_area.w / 20) << c.x0 << " -> " << c.x1;
        EXPECT_LE(c.y1, c.y0);
    }
    // 36 steps in the upper (u) plot and 36 flat ones in the lower (v), less those touching the
    // missing frame 20 and the untracked frame 30 (two each).
    EXPECT_EQ(lines, 2 * (36 - 4));
    // Left end of the (v) plot = the scan's start (row 0), right end = its end (the last row).
    const ui::Rect area = ui.last_plot_area();
    const int y = area.y + area.h / 2;
    ui.input_mouse_move(area.x + 1, y);
    ui.input_mouse_button(true);
    ui.begin_frame(800, 600);
    ws.frame(ui, 0.0);
    ui.end_frame();
    EXPECT_EQ(ws.current_row(), 0u);
    ui.input_mouse_move(area.x + area.w - 2, y);
    ui.begin_frame(800, 600);
    ws.frame(ui, 0.0);
    ui.end_frame();
    EXPECT_EQ(ws.current_row(), rows.size() - 1);
}

}  // namespace
}  // namespace lt
