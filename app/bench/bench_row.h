// One measured variant of `lungtrack bench`: what ran, how long (median and quartiles of
// repeated runs), how accurate, and its peer. Unmeasured fields stay NaN (written empty).
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "app/bench/stats.h"

namespace lt::bench {

struct BenchRow {
    std::string section;   // drr | search | series | sweep-drr | sweep-track
    std::string variant;   // e.g. "trilinear step 0.5"
    std::string engine;    // cpu | gl-llvmpipe | gl-<renderer> | plastimatch | opencv
    Timing time;           // per DRR, per search, or per projection (series)
    std::string time_unit = "s";
    // Accuracy. DRR: against the CPU exact DRR, in line-integral units (mu*mm) and percent of
    // the reference's RMS. Search: against our double-precision NCC map (|delta CC|) and the
    // peak position (px). Series: against the ground truth at the isocentre.
    double err_rms = NAN, err_max = NAN, rel_rms_pct = NAN;
    double peak_offset_px = NAN;
    double within_2mm = NAN, median_mm = NAN, p95_mm = NAN;
    double knob = NAN;       // sweep value (step, binning, radius, scale)
    std::string knob_name;
    std::string peer;        // variant label of the peer row this one is compared with
    double ratio = NAN;      // our median time / the peer's median time
    std::string note;
};

struct BenchReport {
    std::string machine;     // CPU model, cores
    std::string gl;          // GL renderer string, or why there is none
    std::string preset;
    std::string plastimatch; // version, or why it is absent
    int repeats = 0, warmup = 1;
    std::vector<BenchRow> rows;
    std::vector<std::string> notes;   // findings and caveats, one line each
    std::vector<std::string> plots;   // file names of the PNGs written
    std::vector<std::string> recommendations;
};

// Fills `ratio` of every row whose `peer` names another row (by section-independent
// variant + engine label "engine: variant").
void link_peers(std::vector<BenchRow>& rows);
std::string row_label(const BenchRow& r);  // "engine: variant"

std::string to_csv(const BenchReport& rep);
std::string to_markdown(const BenchReport& rep);

}  // namespace lt::bench
