// Real-time rows of `lungtrack bench` (issue #15): the whole series as `lungtrack track` runs it
// (reading the case, building the scene, every projection, writing the results), the time to
// its first tracked projection, and a scan replayed at a frame rate and followed live
// (`track --follow`), with its latency. Each runs this very binary as a user would.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/bench/bench_sections.h"
#include "app/format.h"
#include "core/errors.h"

namespace lt::bench {
namespace {

namespace fs = std::filesystem;

std::string self_exe() {
    std::error_code ec;
    const fs::path p = fs::read_symlink("/proc/self/exe", ec);
    return ec ? std::string("lungtrack") : p.string();
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

nlohmann::json read_summary(const std::string& dir) {
    std::ifstream in(dir + "/summary.json");
    if (!in) throw OutputError(dir + "/summary.json", "the bench's track run left no summary");
    return nlohmann::json::parse(in);
}

double number(const nlohmann::json& j, const char* a, const char* b) {
    return j.contains(a) && j[a].contains(b) && j[a][b].is_number() ? j[a][b].get<double>() : NAN;
}

// The plastimatch exact DRR row of this run (the same machine, the same minutes): the unit the
// whole series is also given in, so runs under different load compare.
const BenchRow* plastimatch_drr(const BenchReport& rep) {
    for (const BenchRow& r : rep.rows)
        if (r.section == "drr" && r.engine == "plastimatch" && r.variant.rfind("exact", 0) == 0 && r.time.runs > 0) return &r;
    return nullptr;
}

// A scan replayed at a frame rate while track --follow runs on it: the latency row.
BenchRow follow_row(const BenchConfig& cfg, const BenchInputs& in, const std::string& exe, const std::string& inputs) {
    const double fps = 15.0;  // the acquisition rate: 66.7 ms a frame
    std::fprintf(cfg.log, "bench: realtime, replay at %g frames/s followed by track --follow\n", fps);
    std::fflush(cfg.log);
    const std::string live = cfg.work_dir + "/realtime_scan", out = cfg.work_dir + "/realtime_follow";
    std::error_code ec;
    fs::remove_all(live, ec);
    // The follower first: it builds its scene and waits; the scan starts once it is ready.
    const std::string log = cfg.work_dir + "/realtime_follow.log";
    const std::string cmd = quoted(exe) + " track" + inputs + " --geometry " + quoted(live + "/geometry.json") +
                            " --follow --timeout-s 60 --out " + quoted(out) + " > " + quoted(log) + " 2>&1 & pid=$!; " +
                            "until grep -q 'track: ready' " + quoted(log) + " || ! kill -0 $pid 2>/dev/null; do sleep 0.05; done; " +
                            quoted(exe) + " replay --from " + quoted(fs::path(in.geometry_path).parent_path().string()) +
                            " --to " + quoted(live) + " --fps " + format_double("%g", fps) + " --quiet > /dev/null; wait $pid";
    const int rc = std::system(cmd.c_str());
    if (rc != 0) throw OutputError(out, "the bench's follow run failed (status " + std::to_string(rc) + ")");
    const nlohmann::json f = read_summary(out);
    BenchRow lat;
    lat.section = "realtime";
    lat.variant = "followed scan replayed at " + format_double("%g", fps) + " frames/s: latency p95 (file complete to row written)";
    lat.engine = "cpu";
    lat.time = summarize({number(f, "latency_ms", "p95") / 1000.0});
    lat.within_2mm = number(f, "groundtruth", "within_2mm");
    lat.median_mm = number(f, "groundtruth", "median_mm");
    lat.p95_mm = number(f, "groundtruth", "p95_mm");
    lat.note = "p50 " + format_double("%.1f", number(f, "latency_ms", "p50")) + " ms, max " +
               format_double("%.1f", number(f, "latency_ms", "max")) + " ms over " +
               std::to_string(f["latency_ms"].value("frames", 0)) + " frames; a frame every " +
               format_double("%.1f", 1000.0 / fps) + " ms";
    return lat;
}


}  // namespace

void bench_realtime(const BenchConfig& cfg, const BenchInputs& in, BenchReport& rep) {
    const std::string exe = self_exe();
    const std::string inputs = " --ct " + quoted(in.ct_path) + " --tumor " + quoted(in.label_path) + " --groundtruth " +
                               quoted(in.truth_path) + " --quiet";
    const int runs = std::max(1, std::min(cfg.repeats, 3));
    std::vector<double> total_s, first_s;
    nlohmann::json last;
    for (int k = 0; k < runs; ++k) {
        std::fprintf(cfg.log, "bench: realtime, whole series as lungtrack track (run %d of %d)\n", k + 1, runs);
        std::fflush(cfg.log);
        const std::string out = cfg.work_dir + "/realtime_track";
        const int rc = std::system(
            (quoted(exe) + " track" + inputs + " --geometry " + quoted(in.geometry_path) + " --out " + quoted(out) + " > /dev/null").c_str());
        if (rc != 0) throw OutputError(out, "the bench's track run failed (status " + std::to_string(rc) + ")");
        last = read_summary(out);
        total_s.push_back(number(last, "timings_s", "total"));
        first_s.push_back(number(last, "timings_s", "first_result"));
    }
    const std::size_t n = in.geometry.projections.size();
    BenchRow whole;
    whole.section = "realtime";
    whole.variant = "whole series as lungtrack track (" + std::to_string(n) + " projections, setup included)";
    whole.engine = "cpu";
    whole.time = summarize(total_s);
    whole.within_2mm = number(last, "groundtruth", "within_2mm");
    whole.median_mm = number(last, "groundtruth", "median_mm");
    whole.p95_mm = number(last, "groundtruth", "p95_mm");
    const auto& t = last["timings_s"];
    auto stage = [&](const char* k) { return format_double("%.1f", t.value(k, NAN)); };
    whole.note = "last run: setup " + stage("setup") + " s, drr " + stage("drr") + ", first search " + stage("first_search") +
                 ", intensify " + stage("intensify") + ", second search " + stage("second_search") + ", loading " +
                 stage("load_projections") + " s on its own thread; DRR method " +
                 last["options"].value("drr_method", std::string("?"));
    if (last.contains("setup_pose") && last["setup_pose"].contains("tracked_while_registering")) {
        const auto& p = last["setup_pose"];
        whole.note += "; setup registration beside the tracker (" + format_double("%.1f", p.value("time_s", NAN)) + " s, CPU " +
                      format_double("%.1f", p.value("cpu_s", NAN)) + " s, " +
                      (p.value("applied", false) ? "pose kept" : "plan kept") + "): " +
                      std::to_string(p.value("tracked_while_registering", 0)) + " frames tracked meanwhile, " +
                      std::to_string(p.value("tracked_again", 0)) + " again";
    }
    if (const BenchRow* p = plastimatch_drr(rep)) {
        whole.peer = row_label(*p) + " DRR";
        whole.ratio = whole.time.median_s / p->time.median_s;
    }
    rep.rows.push_back(whole);

    BenchRow first = whole;
    first.variant = "time to the first tracked projection (command start to its result)";
    first.time = summarize(first_s);
    first.peer.clear();
    first.ratio = NAN;
    first.within_2mm = first.median_mm = first.p95_mm = NAN;
    first.note = "reading the CT and label, building the scene, the first projection's full search (the setup "
                 "registration runs beside it; when it keeps a pose, the first result is the first tracked again)";
    rep.rows.push_back(first);
    rep.rows.push_back(follow_row(cfg, in, exe, inputs));
}

}  // namespace lt::bench
