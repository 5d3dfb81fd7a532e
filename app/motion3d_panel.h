// The workstation's 3D motion panel (issue #13): the tumour's LR, AP and SI positions against
// time (three plots, truth beside them when given) with the current projection's cursor,
// from tracking/motion3d.h's estimate of the trusted rows. Self-contained: the workstation
// hands it an area, its data and the current row; it draws through the UI core only.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/ui/ui.h"
#include "app/workstation_data.h"
#include "tracking/motion3d.h"

namespace lt {

// What the panel plots, built from the rows (pure data: tested without a window).
struct Motion3dTraces {
    Motion3dResult result;
    bool have_truth = false;
    std::string x_label;               // "time (s)" or the acquisition order when the scan has no times
    // Estimate: one entry per trajectory point, a NaN entry between points that are not
    // neighbours in time (an excluded frame, a pause): the plot draws no line across it.
    std::vector<double> x, y[3];       // y: position - mean, mm (lr, ap, si)
    std::vector<double> truth_x, truth_y[3];  // the truth of every row, same breaks rule
    std::vector<double> row_x;         // x of each row (the cursor; NaN when unknown)
    double x_min = 0, x_max = 1;
    double y_min[3] = {-1, -1, -1}, y_max[3] = {1, 1, 1};
};

// Trusted rows (ok/recovered, finite) → estimate → traces. Poulsen's fit needs no planned
// centroid; the view may not have the CT, so a fallback's depth is the isocentre's.
Motion3dTraces build_motion3d_traces(const SeriesData& data, const std::vector<GroundTruthRow>& truth);

class Motion3dPanel {
public:
    explicit Motion3dPanel(std::vector<GroundTruthRow> truth = {}) : truth_(std::move(truth)) {}
    // The three plots, each plot_height (scale-1 pixels) tall, at the current layout position
    // (inside a panel). Re-estimates when the rows changed (while rows are still pending, only
    // when the trusted rows grew by a tenth, so a background run does not refit every frame).
    // Returns the row to show when a plot was clicked or dragged.
    std::optional<std::size_t> draw_plots(ui::Context& ui, const SeriesData& data, std::size_t current_row,
                                          int plot_height);
    // The same filling `area` (a panel of its own).
    std::optional<std::size_t> draw(ui::Context& ui, ui::Rect area, const SeriesData& data, std::size_t current_row);
    const Motion3dTraces& traces() const { return traces_; }

private:
    std::vector<GroundTruthRow> truth_;
    Motion3dTraces traces_;
    std::uint32_t key_ = 0;
    std::size_t trusted_at_fit_ = 0;
    bool built_ = false;
};

// The panel as a section of the workstation's side panel (Workstation::add_panel_section's
// signature): a switch, then the three plots under it; it owns its panel's cache.
std::function<void(ui::Context&, const SeriesData&, std::size_t)> motion3d_panel_section(
    std::vector<GroundTruthRow> truth, int plot_height = 96);

}  // namespace lt
