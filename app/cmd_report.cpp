// `lungtrack report --results DIR --out OUT`: the QA report of a tracked series with the
// physicist's marks, headless (app/qa_report.h). The inputs are those the results remember
// (summary.json "inputs"); --geometry / --groundtruth given here win, and a file whose digest
// differs from the recorded one is reported as a warning line (and on the cover).
#include <cstdio>
#include <string>

#include "app/args.h"
#include "app/commands.h"
#include "app/format.h"
#include "app/qa_report.h"
#include "app/results_inputs.h"
#include "core/printable.h"

namespace lt {

int cmd_report(const CommandArgs& argv) {
    const Args a(argv, {"results", "out", "geometry", "groundtruth", "tolerance-mm", "max-images"}, {"quiet"});
    QaReportRequest q;
    q.results_dir = a.str("results");
    q.out_dir = a.str("out");
    q.tolerance_mm = a.number_or("tolerance-mm", 2.0, 0.0, 1000.0);
    q.max_images = a.int_or("max-images", 200, 0, 100000);
    q.quiet = a.flag("quiet");
    q.command = command_line("report", argv);
    const auto summary = read_summary_json(q.results_dir);
    q.geometry_path = *remembered_input(a, "geometry", summary, q.results_dir, true, q.warnings);
    q.groundtruth_path = remembered_input(a, "groundtruth", summary, q.results_dir, false, q.warnings);
    for (const auto& w : q.warnings) std::fprintf(stderr, "lungtrack report: warning: %s\n", printable(w).c_str());
    const QaReportOutcome r = write_qa_report(q);
    // The physicist's marks decide the report's success rate; against a ground truth the automatic
    // one (error over the tolerance) is printed beside it, named, so neither reads as the other.
    std::string truth;
    if (r.counts.have_truth)
        truth = ", " + format_double("%.1f", 100.0 * r.counts.automatic_success_rate()) + "% against the ground truth (" +
                std::to_string(r.counts.automatic) + " over " + format_double("%.1f", q.tolerance_mm) + " mm)";
    std::printf("report: %s (%d pages), %d projection images; success %.1f%% by the marks (%zu marked)%s\n",
                r.pdf_path.c_str(), r.pages, r.images, 100.0 * r.counts.success_rate(), r.counts.marked, truth.c_str());
    return 0;
}

}  // namespace lt
