#include "app/bench/bench_inputs.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/progress.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "sim/acquisition.h"
#include "tracking/metrics.h"

namespace lt::bench {
namespace fs = std::filesystem;

namespace {
// Bump when the cached content would differ (preset parameters, file set).
constexpr const char* kCacheTag = "lungtrack-bench-cache 1";

std::string read_small(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}
}  // namespace

BenchInputs prepare_inputs(const std::string& cache_root, const std::string& preset, const std::string& variant,
                           std::FILE* log) {
    BenchInputs in;
    sim::SynthConfig config = sim::preset_config(preset);
    sim::apply_variant(config, variant);  // validates the name before anything is written
    const fs::path dir = fs::path(cache_root) / (variant == "none" ? preset : preset + "-" + variant);
    in.dir = dir.string();
    const fs::path marker = dir / "complete.txt";
    const std::string tag = std::string(kCacheTag) + " preset=" + preset +
                            (variant == "none" ? std::string() : " variant=" + variant) + " seed=1\n";
    in.from_cache = fs::exists(marker) && read_small(marker) == tag;
    if (!in.from_cache) {
        std::error_code ec;
        fs::remove(marker, ec);
        create_output_folder(dir.string());
        std::fprintf(log, "bench: simulating the %s preset into %s (cached for later runs)\n", preset.c_str(),
                     dir.string().c_str());
        std::fflush(log);
        const auto t0 = std::chrono::steady_clock::now();
        sim::run_synth(config, dir.string());
        in.synth_s = seconds_since(t0);
    }
    in.ct_path = (dir / "ct.mha").string();
    in.label_path = (dir / "tumor.mha").string();
    in.geometry_path = (dir / "geometry.json").string();
    in.truth_path = (dir / "groundtruth.csv").string();
    in.mu_path = (dir / "ct_mu.mha").string();

    in.geometry = read_geometry_input(in.geometry_path);
    in.ct_hu = read_ct_input(in.ct_path);
    const VolumeU8 label = read_tumor_input(in.label_path, "", in.ct_hu);
    in.scene = make_scene(in.ct_hu, label);
    const auto rows = read_groundtruth_csv(in.truth_path);
    if (rows.size() != in.geometry.projections.size())
        throw InputError(in.truth_path, std::to_string(rows.size()) + " rows for " +
                                            std::to_string(in.geometry.projections.size()) + " projections");
    in.truth_u_px.assign(rows.size(), NAN);
    in.truth_v_px.assign(rows.size(), NAN);
    for (const GroundTruthRow& r : rows) {
        if (r.index < 0 || std::size_t(r.index) >= rows.size())
            throw InputError(in.truth_path, "index " + std::to_string(r.index) + " out of range");
        in.truth_u_px[std::size_t(r.index)] = r.u_px;
        in.truth_v_px[std::size_t(r.index)] = r.v_px;
    }
    if (!in.from_cache || !fs::exists(in.mu_path)) write_metaimage(in.mu_path, in.scene.full.mu, MetaElementType::Float, false);
    if (!in.from_cache) write_text_atomically(marker.string(), tag);
    return in;
}

SeriesResult run_series(ComputeBackend& backend, const BenchInputs& in, const TrackerOptions& opts, std::size_t n,
                        std::FILE* log) {
    n = std::min(n, in.geometry.projections.size());
    Tracker tracker(backend, in.scene, in.geometry, opts);
    std::vector<double> per, errors;
    SeriesResult out;
    Progress bar("  series", n, log == nullptr, log ? log : stderr);
    for (std::size_t i = 0; i < n; ++i) {
        const ImageF proj = load_projection(in.geometry, i);
        const auto t0 = std::chrono::steady_clock::now();
        const TrackResult r = tracker.track(i, proj);
        per.push_back(seconds_since(t0));
        out.full_searches += r.full_search;
        out.tracked += std::isfinite(r.u_px) && std::isfinite(r.v_px);
        errors.push_back(error_at_iso_mm(in.geometry, r.u_px, r.v_px, in.truth_u_px[i], in.truth_v_px[i]));
        bar.update(i + 1);
    }
    for (double s : per) out.total_s += s;
    out.per_projection = summarize(per);
    const ErrorSummary es = summarize_errors(errors);
    out.within_2mm = es.within_2mm;
    out.median_mm = es.median_mm;
    out.p95_mm = es.p95_mm;
    return out;
}

}  // namespace lt::bench
