// The GPU check's results: agreement rows (a GL pass against the CPU reference, with the
// tolerance of the matching test in tests/gl/) and timing rows (medians of repeats), written
// as CSV and Markdown.
#pragma once
#include <string>
#include <vector>

namespace lt::gpucheck {

struct AgreementRow {
    std::string pass;    // e.g. "drr exact"
    std::string metric;  // e.g. "rel RMS vs CPU exact"
    double value = 0.0;
    double tolerance = 0.0;  // pass when value <= tolerance (NaN fails)
    bool ok() const { return value <= tolerance; }
};

struct TimingRow {
    std::string what;     // e.g. "drr exact 512x512 (read back)"
    int runs = 0;
    double median_s = 0.0, q1_s = 0.0, q3_s = 0.0;
    std::string note;
};

struct CheckReport {
    std::string gl_vendor, gl_renderer, gl_version, platform;
    std::string size;  // "full" or "small"
    std::string case_description;
    std::vector<AgreementRow> agreement;
    std::vector<TimingRow> timing;
    std::vector<std::string> notes;
    double total_s = 0.0;
    bool all_ok() const;
};

// Writes OUTDIR/gpucheck.csv and OUTDIR/gpucheck.md (atomically).
void write_report(const CheckReport& r, const std::string& out_dir);

}  // namespace lt::gpucheck
