// The QA record of a tracked series (`lungtrack report`, `track --report`): one PDF
// (report.pdf) a physicist can file — cover (case, software, commands, input digests,
// settings, backend), success rate with a per-angle status strip, u/v against time and
// angle, both CCs with their thresholds, the error histogram (with truth), a contact sheet of
// the misses with their notes, the 3D motion summary (when the results have one) — and the
// PNGs drawn by the same code (trajectory.png, summary.png, misses_contact_sheet.png), the
// per-miss composites (projection_NNNN.png) and marks.csv.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "app/plot/axis.h"
#include "app/plot/chart.h"
#include "app/workstation_data.h"

namespace lt {

struct QaReportRequest {
    std::string results_dir;               // track.csv, summary.json, annotations.json, trajectory3d.csv
    std::string out_dir;
    std::string geometry_path;             // resolved (given or remembered)
    std::optional<std::string> groundtruth_path;
    double tolerance_mm = 2.0;
    int max_images = 200;                  // per-miss composites and automatic-miss tiles
    bool quiet = false;
    std::string command;                   // the command line that made this report
    std::vector<std::string> warnings;     // shown on the cover (input digests that changed)
};

struct QaReportOutcome {
    std::string pdf_path;
    int pages = 0, images = 0;
    MissCounts counts;
};

// Reads every input before writing anything; InputError naming the file on a bad one.
QaReportOutcome write_qa_report(const QaReportRequest& request);

// What the report plots per projection (one entry per track.csv row, in index order): angles
// unwrapped along the scan, times from the geometry, trusted positions (ok, recovered) apart
// from untrusted ones, truth, both CCs, the error at the isocentre.
struct ReportSeries {
    plot::AngleAxis angles;
    std::vector<double> time_s, u, v, u_weak, v_weak, tu, tv, cc1, cc2, err;
    std::vector<int> frame;  // track.csv index: lines join neighbours only
    bool have_times = false, have_truth = false;
};
ReportSeries report_series(const SeriesData& data);
// u (or v) against gantry angle (or time): the chart of the report's pages and trajectory.png.
plot::Chart position_chart(const ReportSeries& s, bool u_axis, bool against_angle);

// 3D motion as `track` writes it (DIR/trajectory3d.csv, HELPERS/DESIGN contract).
struct Motion3dRow {
    int index = 0;
    double time_s = 0, x_mm = 0, y_mm = 0, z_mm = 0, sd_lr_mm = 0, sd_ap_mm = 0, sd_si_mm = 0;
};
std::vector<Motion3dRow> read_trajectory3d_csv(const std::string& path);

}  // namespace lt
