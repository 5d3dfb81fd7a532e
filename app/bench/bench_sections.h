// The measured sections of `lungtrack bench`; each appends rows (and notes) to the report.
#pragma once
#include <cstdio>
#include <string>

#include "app/bench/bench_inputs.h"
#include "app/bench/bench_row.h"

namespace lt {
class GlContext;
}

namespace lt::bench {

struct BenchConfig {
    bool quick = false;
    int repeats = 5, warmup = 1;
    std::string work_dir;         // scratch for peers' files (under --out)
    std::FILE* log = stderr;
    bool quiet = false;           // no progress bars (the section lines stay)
    GlContext* gl = nullptr;      // null: no GL rows (the reason is in the report)
    std::string gl_engine;        // engine label of GL rows, e.g. "gl-llvmpipe"
    bool plastimatch = false;     // found on PATH
    double drr_angle_deg = 30.0;  // the one view DRRs and searches are measured at
    std::size_t series_projections = 0, sweep_projections = 0, gl_series_projections = 0;
};

// DRR rows: CPU exact (the reference), trilinear steps, binning 2/4, GL exact, ray march, slices,
// plastimatch exact and uniform (through its command line, on the same mu and geometry).
void bench_drr(const BenchConfig& cfg, const BenchInputs& in, BenchReport& rep);
// Cross-search rows: the matching window of projection 0 over that projection, whole image and
// constrained, ours (CPU, GL direct / tiled / blend / fft) and OpenCV matchTemplate.
void bench_search(const BenchConfig& cfg, const BenchInputs& in, BenchReport& rep);
// Whole-series rows and tracker sweeps (search radius, window scale, DRR method), scored
// against the ground truth.
void bench_series(const BenchConfig& cfg, const BenchInputs& in, BenchReport& rep);

// Real-time rows (issue #15): the whole series as `lungtrack track` (setup included; with the
// ratio to this run's plastimatch exact DRR when there is one, so call after bench_drr), the time
// to the first result, and the latency of a replayed scan followed by `track --follow`.
void bench_realtime(const BenchConfig& cfg, const BenchInputs& in, BenchReport& rep);
// Bilinear upsampling of a DRR rendered on binned_view(view, b) back to the fine detector.
ImageF upsample_binned(const ImageF& coarse, int binning, int cols, int rows);

struct ImageError {
    double rms = 0.0, max_abs = 0.0, rel_rms_pct = 0.0;
};
ImageError compare_images(const ImageF& img, const ImageF& ref);  // UsageError on a size mismatch

}  // namespace lt::bench
