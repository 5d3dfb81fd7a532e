#include "app/workstation_overlays.h"

#include <algorithm>
#include <cmath>

#include "app/format.h"
#include "app/ui/font.h"

namespace lt {

void draw_tag(ui::Context& ui, int x, int y, const std::string& text, ui::Color c) {
    const int s = ui.scale();
    const int w = ui::text_width_px(text, s) + 4 * s, h = ui::line_height_px(s);
    ui.draw_rect(ui::Rect{x, y, w, h}, ui::Color{0, 0, 0, 170});
    ui.draw_text(x + 2 * s, y, text, c);
}

namespace {

// The tracker's tumour-free DRR of the matching window, at its found place: blended, or as a
// checkerboard with the projection (edges that continue across tiles = good registration).
void draw_drr(ui::Context& ui, const WorkstationLayout& L, const OverlayScene& sc, const OverlayToggles& t) {
    const TrackRow& row = sc.row;
    const bool have_drr = sc.images && !sc.images->drr_window.empty() && !row.first.empty() && !row.pending();
    if (!have_drr || !(t.drr_blend || t.drr_checker)) return;
    const ImageF& d = sc.images->drr_window;
    const WindowLevel wl = sc.fits.drr;
    const ui::Rect wr = L.to_screen(RectI{row.first.x, row.first.y, d.width, d.height});
    if (!t.drr_checker) {
        ui.draw_image(wr, kDrrWindowTextureId, wl.level, wl.window, ui::Colormap::Grey, 128);
        return;
    }
    constexpr int kTiles = 6;
    for (int ty = 0; ty < kTiles; ++ty)
        for (int tx = 0; tx < kTiles; ++tx) {
            if ((tx + ty) % 2) continue;
            const int x0 = wr.x + wr.w * tx / kTiles, x1 = wr.x + wr.w * (tx + 1) / kTiles;
            const int y0 = wr.y + wr.h * ty / kTiles, y1 = wr.y + wr.h * (ty + 1) / kTiles;
            ui.draw_image(ui::Rect{x0, y0, x1 - x0, y1 - y0}, kDrrWindowTextureId, wl.level, wl.window, ui::Colormap::Grey,
                          255, float(tx) / kTiles, float(ty) / kTiles, float(tx + 1) / kTiles, float(ty + 1) / kTiles);
        }
}

// Boxes of both searches with their names, the truth (x) and the tracked centroid (+).
void draw_marks(ui::Context& ui, const WorkstationLayout& L, const OverlayScene& sc, const OverlayToggles& t) {
    const int s = ui.scale(), thick = 2 * s;
    const TrackRow& row = sc.row;
    if (t.matching_window && !row.first.empty()) {
        const ui::Rect r = L.to_screen(row.first);
        ui.draw_box(r, palette::kMatchingWindow, thick);
        draw_tag(ui, r.x, r.y - ui::line_height_px(s) - s, "matching window", palette::kMatchingWindow);
    }
    if (t.tumor_box && !row.second.empty()) {
        const ui::Rect r = L.to_screen(row.second);
        ui.draw_box(r, palette::kTumorBox, thick);
        draw_tag(ui, r.x, r.y + r.h + s, "tumour", palette::kTumorBox);
    }
    const int arm = 7 * s;
    if (t.truth && sc.have_truth && std::isfinite(sc.truth_u)) {
        int x, y;
        L.point_to_screen(sc.truth_u, sc.truth_v, x, y);
        ui.draw_line(x - arm, y - arm, x + arm, y + arm, palette::kTruth, s);
        ui.draw_line(x - arm, y + arm, x + arm, y - arm, palette::kTruth, s);
    }
    if (t.centroid && row.tracked()) {
        int x, y;
        L.point_to_screen(row.u_px, row.v_px, x, y);
        ui.draw_line(x - arm, y, x + arm, y, palette::kTracked, s);
        ui.draw_line(x, y - arm, x, y + arm, palette::kTracked, s);
    }
}

void draw_miss_banners(ui::Context& ui, const WorkstationLayout& L, const OverlayScene& sc) {
    const int s = ui.scale();
    const ui::Rect ir = L.image_rect.intersect(L.image_area);
    int tag_y = ir.y + 4 * s;
    if (sc.marked) {
        ui.draw_box(ir, palette::kMarkedMiss, 3 * s);
        draw_tag(ui, ir.x + 6 * s, tag_y, "MARKED MISS", palette::kMarkedMiss);
        tag_y += ui::line_height_px(s) + 2 * s;
    }
    if (sc.automatic)
        draw_tag(ui, ir.x + 6 * s, tag_y, "AUTOMATIC MISS (error > " + format_double("%.1f", sc.tolerance_mm) + " mm)",
                 palette::kAutoMiss);
}

// Insets, bottom right, right to left: the intensified region the second search ran on, and its NCC map.
void draw_insets(ui::Context& ui, const WorkstationLayout& L, const OverlayScene& sc, const OverlayToggles& t) {
    if (!sc.images || sc.row.pending()) return;
    const int s = ui.scale();
    int inset_right = L.image_area.x + L.image_area.w - 8 * s;
    auto inset = [&](const ImageF& q, int texture, WindowLevel wl, ui::Colormap map, const char* title) {
        const int side = 180 * s;
        const double z = std::min(double(side) / q.width, double(side) / q.height);
        const int w = std::max(1, int(q.width * z)), h = std::max(1, int(q.height * z));
        const int tw = std::max(w, ui::text_width_px(title, s));
        const ui::Rect box{inset_right - tw, L.image_area.y + L.image_area.h - h - 8 * s, w, h};
        ui.draw_rect(ui::Rect{box.x - 2 * s, box.y - ui::line_height_px(s) - 2 * s, tw + 4 * s, box.h + ui::line_height_px(s) + 4 * s},
                     ui::Color{0, 0, 0, 200});
        ui.draw_image(box, texture, wl.level, wl.window, map);
        ui.draw_text(box.x, box.y - ui::line_height_px(s) - s, title, ui.style().text);
        inset_right = box.x - 10 * s;
    };
    if (t.intensified && !sc.images->intensified.empty())
        inset(sc.images->intensified, kIntensifiedTextureId, sc.fits.intensified, ui::Colormap::Grey, "intensified (2nd search)");
    if (t.ncc_second && !sc.images->ncc_second.empty())
        inset(sc.images->ncc_second, kNccSecondTextureId, sc.fits.ncc_second, ui::Colormap::Heat, "NCC, 2nd search");
}

}  // namespace

void draw_overlays(ui::Context& ui, const WorkstationLayout& L, const OverlayScene& sc, const OverlayToggles& t) {
    draw_drr(ui, L, sc, t);
    if (t.ncc_first && sc.images && !sc.images->ncc_first.empty() && !sc.row.pending())
        ui.draw_image(L.to_screen(sc.images->ncc_first_at), kNccFirstTextureId, sc.fits.ncc_first.level,
                      sc.fits.ncc_first.window, ui::Colormap::Heat, 190);
    draw_marks(ui, L, sc, t);
    draw_miss_banners(ui, L, sc);
    draw_insets(ui, L, sc, t);
}

}  // namespace lt
