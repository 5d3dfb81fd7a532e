// What the workstation draws over the projection: the tracker's DRR (blended or as a
// checkerboard), the first search's NCC heat map, the matching window and tumour boxes with
// their tags, the tracked centroid and the ground truth, the miss banners, and the insets
// (intensified region, second search's NCC). Each switch is one of OverlayToggles.
#pragma once
#include <string>

#include "app/ui/ui.h"
#include "app/workstation_data.h"
#include "app/workstation_layout.h"
#include "app/workstation_state.h"

namespace lt {

struct OverlayToggles {
    bool matching_window = true, tumor_box = true, centroid = true, truth = true, auto_window = true;
    bool drr_blend = false, drr_checker = false, intensified = false, ncc_first = false, ncc_second = false;
};

// The current projection as the overlays see it.
struct OverlayScene {
    const TrackRow& row;
    double truth_u = 0, truth_v = 0;  // NaN when unknown
    bool have_truth = false;
    bool marked = false, automatic = false;  // a marked miss, an automatic miss
    double tolerance_mm = 0;
    const TrackImages* images = nullptr;     // the tracker's images of this projection, if any
    const TrackImageFits& fits;
};

// Draws every overlay the toggles switch on, in the order they stack (clipped by the caller).
void draw_overlays(ui::Context& ui, const WorkstationLayout& L, const OverlayScene& scene, const OverlayToggles& toggles);

// A label on a dark background (boxes' names, banners).
void draw_tag(ui::Context& ui, int x, int y, const std::string& text, ui::Color c);

}  // namespace lt
