#include "app/motion3d_panel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "app/format.h"

namespace lt {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kAxisName[3] = {"LR x", "AP y", "SI z"};

bool trusted(const TrackRow& r) { return (r.status == "ok" || r.status == "recovered") && r.tracked(); }

void range_of(const std::vector<double>& a, double& lo, double& hi) {
    for (double v : a)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
}

}  // namespace

Motion3dTraces build_motion3d_traces(const SeriesData& data, const std::vector<GroundTruthRow>& truth) {
    Motion3dTraces t;
    const CbctGeometry& g = data.geometry();
    std::vector<Motion3dObservation> obs;
    for (const TrackRow& r : data.rows())
        if (trusted(r) && r.index >= 0 && std::size_t(r.index) < g.projections.size())
            obs.push_back({std::size_t(r.index), r.u_px, r.v_px});
    t.result = estimate_motion3d(g, obs, g.isocenter_mm);
    const Motion3dResult& res = t.result;
    t.x_label = res.time_ordered ? "time (s)" : "projection (acquisition order: the scan has no times)";
    auto x_of = [&](std::size_t projection) {
        return res.time_ordered ? g.projections[projection].time_s : double(projection);
    };
    for (const Motion3dPoint& p : res.trajectory) {
        if (!p.continues && !t.x.empty()) {
            t.x.push_back(kNan);
            for (auto& y : t.y) y.push_back(kNan);
        }
        t.x.push_back(x_of(p.projection));
        for (int a = 0; a < 3; ++a) t.y[a].push_back(p.position_mm[a] - res.mean_mm[a]);
    }
    t.row_x.reserve(data.size());
    for (const TrackRow& r : data.rows())
        t.row_x.push_back(r.index >= 0 && std::size_t(r.index) < g.projections.size() ? x_of(std::size_t(r.index)) : kNan);

    // Truth of every projection it knows, in the same order; a line only between consecutive projections.
    std::map<std::size_t, glm::dvec3> at;
    for (const GroundTruthRow& r : truth)
        if (r.index >= 0 && std::size_t(r.index) < g.projections.size() && r.tumor_mm != glm::dvec3(0.0))
            at[std::size_t(r.index)] = r.tumor_mm;
    t.have_truth = !at.empty() && res.frames_used > 0;
    if (t.have_truth) {
        std::vector<std::size_t> order;
        for (const auto& [k, v] : at) order.push_back(k);
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x_of(a) < x_of(b); });
        for (std::size_t i = 0; i < order.size(); ++i) {
            if (i > 0 && order[i] != order[i - 1] + 1) {
                t.truth_x.push_back(kNan);
                for (auto& y : t.truth_y) y.push_back(kNan);
            }
            t.truth_x.push_back(x_of(order[i]));
            for (int a = 0; a < 3; ++a) t.truth_y[a].push_back(at[order[i]][a] - res.mean_mm[a]);
        }
    }
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    range_of(t.row_x, lo, hi);
    if (!(hi > lo)) lo = 0, hi = 1;
    t.x_min = lo, t.x_max = hi;
    for (int a = 0; a < 3; ++a) {
        double ylo = -1.0, yhi = 1.0;  // at least ±1 mm: a still axis is not magnified into noise
        range_of(t.y[a], ylo, yhi);
        range_of(t.truth_y[a], ylo, yhi);
        const double pad = 0.08 * (yhi - ylo);
        t.y_min[a] = ylo - pad, t.y_max[a] = yhi + pad;
    }
    return t;
}

std::optional<std::size_t> Motion3dPanel::draw(ui::Context& ui, ui::Rect area, const SeriesData& data,
                                               std::size_t current_row) {
    const int s = ui.scale();
    ui.begin_panel(area);
    const auto picked = draw_plots(ui, data, current_row, (area.h - 4 * ui.style().padding * s) / (3 * s));
    ui.end_panel();
    return picked;
}

std::optional<std::size_t> Motion3dPanel::draw_plots(ui::Context& ui, const SeriesData& data, std::size_t current_row,
                                                     int h) {
    // What the estimate depends on: each row's index, position and trust.
    std::uint32_t key = ui::kFnvOffset;
    std::size_t n_trusted = 0;
    bool pending = false;
    for (const TrackRow& r : data.rows()) {
        const bool tr = trusted(r);
        n_trusted += tr;
        pending = pending || r.pending();
        const double uv[2] = {tr ? r.u_px : 0.0, tr ? r.v_px : 0.0};
        key = ui::fnv1a(&r.index, sizeof r.index, key);
        key = ui::fnv1a(uv, sizeof uv, key);
        key = ui::fnv1a(&tr, sizeof tr, key);
    }
    const bool grew = n_trusted * 10 >= trusted_at_fit_ * 11 || n_trusted < trusted_at_fit_;
    if (!built_ || (key != key_ && (!pending || grew))) {
        traces_ = build_motion3d_traces(data, truth_);
        key_ = key;
        trusted_at_fit_ = n_trusted;
        built_ = true;
    }
    const Motion3dTraces& t = traces_;
    const Motion3dResult& res = t.result;
    ui.push_id("motion3d");
    {
        std::string line = to_string(res.method) + ", " + std::to_string(res.frames_used) + " frames";
        if (!res.ok()) line += ", " + to_string(res.status);
        if (!res.rejected.empty()) line += ", " + std::to_string(res.rejected.size()) + " rejected";
        line += t.have_truth ? "; blue 3D, green truth" : "; minus the mean";
        ui.layout_row({0});
        ui.label(line, ui.style().text_dim);
    }
    std::optional<std::size_t> picked;
    const double cursor = current_row < t.row_x.size() ? t.row_x[current_row] : kNan;
    for (int a = 0; a < 3; ++a) {
        ui::PlotSpec p;
        p.x_min = t.x_min, p.x_max = t.x_max, p.y_min = t.y_min[a], p.y_max = t.y_max[a];
        if (std::isfinite(cursor)) p.cursor_x = cursor;
        // The plots show position - mean; the title says the mean and SD (mm).
        std::string title = kAxisName[a];
        if (res.frames_used > 0)
            title += "  mean " + format_double("%.1f", res.mean_mm[a]) + "  SD " + format_double("%.2f", res.sd_mm[a]) + " mm";
        p.title = title;
        if (a == 2) p.x_label = t.x_label;
        p.series.push_back(ui::PlotSeries{t.x.data(), t.y[a].data(), t.x.size(), ui::Color{120, 180, 255, 255}, false});
        if (t.have_truth)
            p.series.push_back(ui::PlotSeries{t.truth_x.data(), t.truth_y[a].data(), t.truth_x.size(),
                                              ui::Color{60, 230, 90, 255}, false});
        if (auto x = ui.plot(kAxisName[a], p, h)) {
            // The row nearest the clicked x.
            double best = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < t.row_x.size(); ++i)
                if (std::abs(t.row_x[i] - *x) < best) best = std::abs(t.row_x[i] - *x), picked = i;
        }
    }
    ui.pop_id();
    return picked;
}

std::function<void(ui::Context&, const SeriesData&, std::size_t)> motion3d_panel_section(std::vector<GroundTruthRow> truth,
                                                                                    int plot_height) {
    struct State {
        Motion3dPanel panel;
        bool shown = true;
    };
    auto st = std::make_shared<State>(State{Motion3dPanel(std::move(truth)), true});
    return [st, plot_height](ui::Context& ui, const SeriesData& data, std::size_t row) {
        ui.layout_row({0});
        ui.toggle("3D motion: LR / AP / SI against time", st->shown);
        ui.tooltip("The tumour's 3D position per projection (Poulsen's fit of the trusted rows)");
        if (st->shown) st->panel.draw_plots(ui, data, row, plot_height);
    };
}

}  // namespace lt
