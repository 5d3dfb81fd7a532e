// The pages of the QA report (app/qa_report.h), drawn with app/plot on A4 portrait pages in
// points: internal to the report, shared by its PDF and the PNGs drawn by the same code.
#pragma once
#include <cairo.h>

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/annotations.h"
#include "app/qa_report.h"
#include "app/plot/surface.h"

namespace lt::qa {

inline constexpr double kW = plot::kA4WidthPt, kH = plot::kA4HeightPt, kM = 42.0, kCW = kW - 2 * kM;
inline constexpr int kSheetCols = 4, kSheetRows = 4;  // contact-sheet tiles per page

// Everything the pages draw, computed once.
struct ReportData {
    const SeriesData* data = nullptr;
    const Annotations* marks = nullptr;
    nlohmann::json summary;
    std::vector<std::string> warnings;
    std::string command, results_dir, patient;
    std::vector<std::pair<std::string, std::string>> used_inputs;  // (name, path) this report read
    ReportSeries s;
    std::vector<Motion3dRow> motion;
    std::vector<GroundTruthRow> truth;  // groundtruth.csv (its 3D x/y/z beside the 3D estimate)
    MissCounts counts;
    double tolerance_mm = 2.0, recover_cc = NAN, weak_cc = NAN;
    std::vector<std::size_t> sheet;  // rows on the contact sheet
    std::vector<cairo_surface_t*> tiles;
    std::vector<RectI> tile_crop;
    ~ReportData() {
        for (auto* t : tiles) cairo_surface_destroy(t);
    }
};

// A string member of nested objects (j[k0][k1]...), `fallback` when absent or empty.
std::string jstr(const nlohmann::json& j, std::initializer_list<const char*> keys, const std::string& fallback);

void page_footer(cairo_t* cr, const ReportData& d, int page, int pages);
void cover(cairo_t* cr, const ReportData& d);
void success_page(cairo_t* cr, const ReportData& d);
void positions_page(cairo_t* cr, const ReportData& d, bool against_angle);
void cc_page(cairo_t* cr, const ReportData& d);
void error_page(cairo_t* cr, const ReportData& d);
void sheet_page(cairo_t* cr, const ReportData& d, std::size_t first, std::size_t count);
void empty_sheet_page(cairo_t* cr, const ReportData& d);
void motion_page(cairo_t* cr, const ReportData& d);
// The tiles d.sheet[first, first + count) at (x0, y0), kSheetCols across `width`; the legend line.
void contact_sheet(cairo_t* cr, const ReportData& d, std::size_t first, std::size_t count, double x0, double y0, double width);
void sheet_legend(cairo_t* cr, double y, bool truth);

}  // namespace lt::qa
