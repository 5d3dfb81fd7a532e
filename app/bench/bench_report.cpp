#include <cstdio>
#include <map>
#include <sstream>

#include "app/bench/bench_row.h"

namespace lt::bench {
namespace {

std::string num(double v, const char* f = "%.6g") {
    if (std::isnan(v)) return "";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// CSV field: quoted when it holds a comma or quote.
std::string field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string o = "\"";
    for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
    return o + "\"";
}

// Seconds in a unit a reader takes in at a glance.
std::string human_s(double s) {
    if (std::isnan(s)) return "-";
    if (s < 1e-3) return num(s * 1e6, "%.0f µs");
    if (s < 1.0) return num(s * 1e3, "%.1f ms");
    return num(s, "%.2f s");
}

std::string accuracy(const BenchRow& r) {
    std::ostringstream o;
    if (!std::isnan(r.rel_rms_pct))
        o << "RMS " << num(r.rel_rms_pct, "%.3g") << " %, max " << num(r.err_max, "%.3g") << " µ·mm";
    else if (!std::isnan(r.err_max))
        o << "max |ΔCC| " << num(r.err_max, "%.2g") << ", peak Δ " << num(r.peak_offset_px, "%.2g") << " px";
    if (!std::isnan(r.within_2mm))
        o << (o.tellp() > 0 ? "; " : "") << num(100.0 * r.within_2mm, "%.1f") << " % ≤ 2 mm, median "
          << num(r.median_mm, "%.2f") << " mm";
    const std::string s = o.str();
    return s.empty() ? "-" : s;
}

}  // namespace

std::string row_label(const BenchRow& r) { return r.engine + ": " + r.variant; }

void link_peers(std::vector<BenchRow>& rows) {
    std::map<std::string, double> median;
    for (const BenchRow& r : rows)
        if (r.time.runs > 0) median[r.section + "|" + row_label(r)] = r.time.median_s;
    for (BenchRow& r : rows) {
        if (r.peer.empty() || r.time.runs == 0) continue;
        const auto it = median.find(r.section + "|" + r.peer);
        if (it != median.end() && it->second > 0.0) r.ratio = r.time.median_s / it->second;
    }
}

std::string to_csv(const BenchReport& rep) {
    std::ostringstream o;
    o << "section,variant,engine,runs,median_s,q1_s,q3_s,min_s,max_s,err_rms,err_max,rel_rms_pct,peak_offset_px,"
         "within_2mm,median_err_mm,p95_err_mm,knob_name,knob,peer,ratio_to_peer,note\n";
    for (const BenchRow& r : rep.rows) {
        o << field(r.section) << ',' << field(r.variant) << ',' << field(r.engine) << ',' << r.time.runs << ','
          << num(r.time.median_s) << ',' << num(r.time.q1_s) << ',' << num(r.time.q3_s) << ',' << num(r.time.min_s)
          << ',' << num(r.time.max_s) << ',' << num(r.err_rms) << ',' << num(r.err_max) << ',' << num(r.rel_rms_pct)
          << ',' << num(r.peak_offset_px) << ',' << num(r.within_2mm) << ',' << num(r.median_mm) << ',' << num(r.p95_mm) << ','
          << field(r.knob_name) << ',' << num(r.knob) << ',' << field(r.peer) << ',' << num(r.ratio, "%.4g") << ','
          << field(r.note) << '\n';
    }
    return o.str();
}

std::string to_markdown(const BenchReport& rep) {
    std::ostringstream o;
    o << "# lungtrack bench\n\n";
    o << "- machine: " << rep.machine << "\n- GL: " << rep.gl << "\n- inputs: synth preset `" << rep.preset
      << "`\n- plastimatch: " << rep.plastimatch << "\n- timing: " << rep.warmup << " warm-up run(s), then "
      << rep.repeats << " timed runs per variant; median and inter-quartile range (q1-q3). Series rows: one run, "
                        "the spread is over projections.\n\n";
    static const std::pair<const char*, const char*> sections[] = {
        {"drr", "DRR (one full-detector DRR of the full CT)"},
        {"search", "Cross search (matching window over one projection)"},
        {"series", "Whole series, end to end (time per projection)"},
        {"sweep-drr", "Sweep: DRR step, method and detector binning"},
        {"sweep-track", "Sweep: tracker knobs (time per projection)"},
        {"realtime", "Real time: the whole series as lungtrack track runs it, the first result, a followed scan"},
    };
    for (const auto& [key, title] : sections) {
        bool any = false;
        for (const BenchRow& r : rep.rows) any |= r.section == key;
        if (!any) continue;
        o << "## " << title << "\n\n| variant | engine | median | q1-q3 | runs | accuracy | ours/peer | note |\n"
          << "|---|---|---|---|---|---|---|---|\n";
        for (const BenchRow& r : rep.rows) {
            if (r.section != key) continue;
            o << "| " << r.variant << " | " << r.engine << " | " << (r.time.runs ? human_s(r.time.median_s) : "-")
              << " | " << (r.time.runs ? human_s(r.time.q1_s) + " - " + human_s(r.time.q3_s) : "-") << " | "
              << r.time.runs << " | " << accuracy(r) << " | "
              << (std::isnan(r.ratio) ? std::string("-") : num(r.ratio, "%.3g") + " vs " + r.peer) << " | " << r.note
              << " |\n";
        }
        o << "\n";
    }
    if (!rep.plots.empty()) {
        o << "## Plots (time vs error; the Pareto front is joined and ringed)\n\n";
        for (const std::string& p : rep.plots) o << "![" << p << "](" << p << ")\n\n";
    }
    if (!rep.recommendations.empty()) {
        o << "## Recommended defaults\n\n";
        for (const std::string& s : rep.recommendations) o << "- " << s << "\n";
        o << "\n";
    }
    if (!rep.notes.empty()) {
        o << "## Notes\n\n";
        for (const std::string& s : rep.notes) o << "- " << s << "\n";
        o << "\n";
    }
    return o.str();
}

}  // namespace lt::bench
