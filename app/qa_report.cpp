#include "app/qa_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/annotations.h"
#include "app/format.h"
#include "app/plot/chart.h"
#include "app/plot/surface.h"
#include "app/progress.h"
#include "app/qa_report_pages.h"
#include "app/report.h"
#include "app/results_inputs.h"
#include "app/workstation_tracking.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/sha256.h"
#include "io/case_inputs.h"
#include "io/csv.h"
#include "io/groundtruth.h"
#include "io/projection_io.h"

namespace lt {

namespace fs = std::filesystem;
using namespace plot;

std::vector<Motion3dRow> read_trajectory3d_csv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot be read");
    std::string line;
    if (!std::getline(in, line) || line.rfind("index,time_s,x_mm,y_mm,z_mm,sd_lr_mm,sd_ap_mm,sd_si_mm", 0) != 0)
        throw InputError(path, "header is not index,time_s,x_mm,y_mm,z_mm,sd_lr_mm,sd_ap_mm,sd_si_mm");
    std::vector<Motion3dRow> rows;
    int n = 1;
    while (std::getline(in, line)) {
        ++n;
        if (line.empty()) continue;
        if (rows.size() > 1000000) throw InputError(path, "more than a million rows");
        std::vector<double> v;
        for (const std::string& cell : split_csv_line(line)) {
            char* end = nullptr;
            const double d = std::strtod(cell.c_str(), &end);
            v.push_back(cell.empty() || end != cell.c_str() + cell.size() ? NAN : d);
        }
        if (v.size() < 8 || !std::isfinite(v[0]) || !std::isfinite(v[1]))
            throw InputError(path, "line " + std::to_string(n) + ": expected 8 numbers");
        rows.push_back(Motion3dRow{int(v[0]), v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
    }
    return rows;
}

using namespace qa;

namespace {

using PngMeta = std::vector<std::pair<std::string, std::string>>;

// A tracker threshold from summary.json's settings (older results: "options"), NaN when absent.
double recorded_threshold(const nlohmann::json& summary, const char* key) {
    const nlohmann::json st = summary.contains("settings") ? summary["settings"] : summary.value("options", nlohmann::json::object());
    return st.contains(key) && st[key].is_number() ? st[key].get<double>() : NAN;
}

// What the pages show besides the series: the summary, the inputs, the 3D motion, the thresholds.
void fill_report_data(const QaReportRequest& q, const SeriesData& data, const Annotations& marks,
                      std::vector<GroundTruthRow> truth_rows, ReportData& d) {
    d.data = &data;
    d.marks = &marks;
    d.summary = read_summary_json(q.results_dir);
    d.warnings = q.warnings;
    d.command = q.command;
    d.results_dir = fs::absolute(q.results_dir).lexically_normal().string();
    d.used_inputs.push_back({"geometry", q.geometry_path});
    if (q.groundtruth_path) d.used_inputs.push_back({"groundtruth", *q.groundtruth_path});
    d.tolerance_mm = q.tolerance_mm;
    d.truth = std::move(truth_rows);
    d.patient = jstr(d.summary, {"case", "patient_id"}, "not recorded");
    const std::string traj3d = (fs::path(q.results_dir) / "trajectory3d.csv").string();
    if (fs::exists(traj3d)) d.motion = read_trajectory3d_csv(traj3d);
    d.recover_cc = recorded_threshold(d.summary, "recover_below_cc");
    d.weak_cc = recorded_threshold(d.summary, "weak_second_cc");
    d.s = report_series(data);
    d.counts = data.counts(marks);
}

// The misses on the contact sheet: every marked one, automatic ones up to max_images.
std::vector<std::size_t> sheet_rows(const SeriesData& data, const Annotations& marks, int max_images) {
    std::vector<std::size_t> sheet;
    int automatic_left = max_images;
    for (std::size_t i = 0; i < data.size(); ++i) {
        const bool marked = marks.is_miss(data.rows()[i].index), autom = data.automatic_miss(i);
        if (marked || (autom && automatic_left-- > 0)) sheet.push_back(i);
    }
    return sheet;
}

// The caption burned into a miss's projection_NNNN.png.
std::string miss_caption(const ReportData& d, std::size_t i) {
    const TrackRow& r = d.data->rows()[i];
    const double e = d.data->error_mm(i);
    const bool marked = d.marks->is_miss(r.index);
    std::string caption = "#" + std::to_string(r.index) + "  " + format_double("%.2f", r.angle_deg) + " deg  cc1 " +
                          format_double("%.3f", r.cc_first) + " cc2 " + format_double("%.3f", r.cc_second) + "  err " +
                          (std::isfinite(e) ? format_double("%.2f", e) + " mm" : std::string("-")) +
                          (marked ? "  MARKED MISS" : "") + (d.data->automatic_miss(i) ? "  AUTO MISS" : "");
    if (marked && !d.marks->note(r.index).empty()) caption += "  note: " + d.marks->note(r.index);
    return caption;
}

// One contact-sheet tile per miss (the square around its first window) and, for the first
// max_images, its composite PNG; returns how many composites were written.
int draw_misses(const QaReportRequest& q, const CbctGeometry& geometry, ReportData& d) {
    int images = 0;
    Progress bar("report", d.sheet.size(), q.quiet);
    for (std::size_t k = 0; k < d.sheet.size(); ++k) {
        const std::size_t i = d.sheet[k];
        const TrackRow& r = d.data->rows()[i];
        const ImageF proj = load_projection(geometry, std::size_t(r.index));
        float level = 0, window = 1;
        auto_window_level(proj, level, window);
        const RectI c = r.first.empty() ? RectI{0, 0, proj.width, proj.height} : r.first;
        const int side = std::max({c.w, c.h, 16}) + 8;
        const RectI crop{c.x + c.w / 2 - side / 2, c.y + c.h / 2 - side / 2, side, side};
        d.tiles.push_back(grey_surface(proj, crop, level - 0.5f * window, level + 0.5f * window));
        d.tile_crop.push_back(crop);
        if (images < q.max_images) {
            char name[64];
            std::snprintf(name, sizeof name, "projection_%04d.png", r.index);
            const TruthPoint tp{std::isfinite(d.s.tu[i]), d.s.tu[i], d.s.tv[i]};
            write_projection_report_png((fs::path(q.out_dir) / name).string(), proj, to_track_result(r), tp, miss_caption(d, i));
            ++images;
        }
        bar.update(k + 1);
    }
    return images;
}

// The PDF's pages in order; the contact sheet takes as many pages as it needs.
std::vector<std::function<void(cairo_t*)>> report_pages(const ReportData& d) {
    std::vector<std::function<void(cairo_t*)>> pages;
    pages.push_back([&](cairo_t* cr) { cover(cr, d); });
    pages.push_back([&](cairo_t* cr) { success_page(cr, d); });
    pages.push_back([&](cairo_t* cr) { positions_page(cr, d, false); });
    pages.push_back([&](cairo_t* cr) { positions_page(cr, d, true); });
    pages.push_back([&](cairo_t* cr) { cc_page(cr, d); });
    if (d.counts.have_truth) pages.push_back([&](cairo_t* cr) { error_page(cr, d); });
    const std::size_t per_page = kSheetCols * kSheetRows;
    for (std::size_t first = 0; first < d.sheet.size(); first += per_page)
        pages.push_back([&, first](cairo_t* cr) { sheet_page(cr, d, first, std::min(per_page, d.sheet.size() - first)); });
    if (d.sheet.empty())
        pages.push_back([&](cairo_t* cr) { empty_sheet_page(cr, d); });
    if ((d.summary.contains("motion3d") && d.summary["motion3d"].is_object()) || !d.motion.empty())
        pages.push_back([&](cairo_t* cr) { motion_page(cr, d); });
    return pages;
}

// trajectory.png, summary.png and misses_contact_sheet.png, by the pages' drawing code.
void write_report_pngs(const std::string& out_dir, const ReportData& d, const PngMeta& meta) {
    write_png((fs::path(out_dir) / "trajectory.png").string(), int(2 * (kCW + 16)), 2 * 418, 2.0,
              [&](cairo_t* cr) {
                  cairo_translate(cr, -kM + 8, -kM + 4);
                  draw_chart(cr, position_chart(d.s, true, true), Box{kM, kM, kCW, 200});
                  draw_chart(cr, position_chart(d.s, false, true), Box{kM, kM + 210, kCW, 200});
              },
              meta);
    write_png((fs::path(out_dir) / "summary.png").string(), 1190, 1684, 2.0, [&](cairo_t* cr) { success_page(cr, d); }, meta);
    if (d.sheet.empty()) return;
    const std::size_t n = std::min<std::size_t>(d.sheet.size(), 64);
    const double tw = (kCW - (kSheetCols - 1) * 8) / kSheetCols, th = tw + 44 + 8;
    const double h = 30 + double((n + kSheetCols - 1) / kSheetCols) * th;
    write_png((fs::path(out_dir) / "misses_contact_sheet.png").string(), int(2 * (kCW + 16)), int(2 * h), 2.0,
              [&](cairo_t* cr) {
                  cairo_translate(cr, -kM + 8, -kM + 12);
                  sheet_legend(cr, kM + 6, d.s.have_truth);
                  contact_sheet(cr, d, 0, n, kM, kM + 16, kCW);
              },
              meta);
}

std::string csv_quote(const std::string& s) {
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

// marks.csv: the marked and automatic misses (index order), the automatic verdict beside the mark.
std::string marks_csv(const SeriesData& data, const Annotations& marks) {
    std::ostringstream m;
    m << "index,angle_deg,marked,automatic,error_mm,note\n";
    for (std::size_t i = 0; i < data.size(); ++i) {
        const TrackRow& r = data.rows()[i];
        const bool marked = marks.is_miss(r.index), automatic = data.automatic_miss(i);
        if (!marked && !automatic) continue;
        const double e = data.error_mm(i);
        m << r.index << ',' << format_double("%.4f", r.angle_deg) << ',' << int(marked) << ',' << int(automatic) << ','
          << (std::isnan(e) ? std::string("") : std::isinf(e) ? std::string("inf") : format_double("%.4f", e)) << ','
          << csv_quote(marks.note(r.index)) << '\n';
    }
    return m.str();
}

}  // namespace

QaReportOutcome write_qa_report(const QaReportRequest& q) {
    // Inputs first: nothing is written when one of them is wrong.
    const CbctGeometry geometry = read_geometry_input(q.geometry_path);
    const std::string csv_path = (fs::path(q.results_dir) / "track.csv").string();
    const std::string ann_path = (fs::path(q.results_dir) / "annotations.json").string();
    std::vector<TrackRow> rows = read_track_csv(csv_path);
    std::vector<GroundTruthRow> truth_rows;
    if (q.groundtruth_path) truth_rows = read_groundtruth_csv(*q.groundtruth_path);
    const SeriesData data(geometry, rows, truth_rows, q.tolerance_mm);
    const Annotations marks = Annotations::load(ann_path, geometry.projections.size());
    ReportData d;
    fill_report_data(q, data, marks, truth_rows, d);

    create_output_folder(q.out_dir);

    d.sheet = sheet_rows(data, marks, q.max_images);
    const PngMeta meta = {
        {"Software", std::string("lungtrack ") + LT_VERSION},
        {"lungtrack:track.csv", sha256_of_path(csv_path)},
        {"lungtrack:geometry", sha256_of_path(q.geometry_path)},
        {"lungtrack:annotations.json", fs::exists(ann_path) ? sha256_of_path(ann_path) : "none"},
        {"lungtrack:groundtruth.csv", q.groundtruth_path ? sha256_of_path(*q.groundtruth_path) : "none"}};
    QaReportOutcome out;
    out.images = draw_misses(q, geometry, d);

    const std::vector<std::function<void(cairo_t*)>> pages = report_pages(d);
    out.pdf_path = (fs::path(q.out_dir) / "report.pdf").string();
    out.pages = int(pages.size());
    PdfInfo info{"lungtrack QA report: patient " + d.patient, "lungtrack " LT_VERSION, "tumour tracking QA of " + d.results_dir,
                 "lungtrack " LT_VERSION " (cairo)"};
    write_pdf(out.pdf_path, info, out.pages, [&](cairo_t* cr, int p) {
        pages[std::size_t(p)](cr);
        page_footer(cr, d, p, out.pages);
    });
    write_report_pngs(q.out_dir, d, meta);
    write_text_atomically((fs::path(q.out_dir) / "marks.csv").string(), marks_csv(data, marks));
    out.counts = d.counts;
    return out;
}

}  // namespace lt
