// The inputs `lungtrack bench` measures on: a synth series (cached, so repeated benches
// skip the simulation), its scene, ground truth, and a mu-valued copy of the CT for peers.
#pragma once
#include <cstdio>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"
#include "renderer/scene.h"
#include "app/bench/stats.h"
#include "tracking/tracker.h"

namespace lt::bench {

struct BenchInputs {
    std::string dir;              // cache folder of this preset
    std::string ct_path, label_path, geometry_path, truth_path;
    std::string mu_path;          // the full scene's mu (1/mm) as float MetaImage (plastimatch -P none)
    CbctGeometry geometry;
    VolumeF ct_hu;
    Scene scene;
    std::vector<double> truth_u_px, truth_v_px;  // per projection
    bool from_cache = false;
    double synth_s = 0.0;         // time spent simulating (0 when cached)
};

// Synthesises `preset` into cache_root/<preset> unless a complete copy is there (a marker file
// written last says so), then reads it back through the same readers `track` uses.
// `variant` is a synth variant ("none", "fast-breathing", ...); each preset/variant pair has its
// own cache folder.
BenchInputs prepare_inputs(const std::string& cache_root, const std::string& preset, const std::string& variant,
                           std::FILE* log);

// Runs of the tracker over projections [0, n) of the inputs.
struct SeriesResult {
    Timing per_projection;       // tracker.track() only (loading excluded)
    double total_s = 0.0;
    int full_searches = 0, tracked = 0;
    double within_2mm = NAN, median_mm = NAN, p95_mm = NAN;
};
// Progress (app/progress.h) goes to `log` when not null: a bar on a terminal, lines in a log.
SeriesResult run_series(ComputeBackend& backend, const BenchInputs& in, const TrackerOptions& opts, std::size_t n,
                        std::FILE* log = nullptr);

}  // namespace lt::bench
