#include "tools/gpucheck/check_report.h"

#include <cstdio>
#include <sstream>

#include "core/atomic_file.h"

namespace lt::gpucheck {
namespace {

std::string num(double v, const char* fmt = "%.4g") {
    char b[64];
    std::snprintf(b, sizeof b, fmt, v);
    return b;
}

// CSV fields here never hold quotes; commas are quoted.
std::string field(const std::string& s) { return s.find(',') == std::string::npos ? s : "\"" + s + "\""; }

}  // namespace

bool CheckReport::all_ok() const {
    for (const AgreementRow& a : agreement)
        if (!a.ok()) return false;
    return true;
}

void write_report(const CheckReport& r, const std::string& out_dir) {
    std::ostringstream csv;
    csv << "kind,name,metric,value,tolerance_or_q1,q3,runs,ok\n";
    for (const AgreementRow& a : r.agreement)
        csv << "agreement," << field(a.pass) << "," << field(a.metric) << "," << num(a.value, "%.6g") << ","
            << num(a.tolerance, "%.3g") << ",,," << (a.ok() ? "true" : "false") << "\n";
    for (const TimingRow& t : r.timing)
        csv << "timing," << field(t.what) << ",median_s," << num(t.median_s, "%.6g") << "," << num(t.q1_s, "%.6g")
            << "," << num(t.q3_s, "%.6g") << "," << t.runs << ",\n";
    write_text_atomically(out_dir + "/gpucheck.csv", csv.str());

    std::ostringstream md;
    md << "# GPU check (" << r.size << " size)\n\n";
    md << "- GL vendor: " << r.gl_vendor << "\n- GL renderer: " << r.gl_renderer << "\n- GL version: " << r.gl_version
       << "\n- platform: " << r.platform << "\n- case: " << r.case_description << "\n- total: " << num(r.total_s, "%.1f")
       << " s\n- agreement: " << (r.all_ok() ? "all passes within tolerance" : "SOME PASSES OUT OF TOLERANCE") << "\n\n";
    md << "## Agreement with the CPU reference\n\n| pass | metric | value | tolerance | ok |\n|---|---|---|---|---|\n";
    for (const AgreementRow& a : r.agreement)
        md << "| " << a.pass << " | " << a.metric << " | " << num(a.value, "%.3g") << " | " << num(a.tolerance, "%.3g")
           << " | " << (a.ok() ? "yes" : "**no**") << " |\n";
    md << "\n## Timings (medians of repeats)\n\n| what | runs | median | q1 | q3 | note |\n|---|---|---|---|---|---|\n";
    auto t_ms = [](double s) { return s < 1.0 ? num(s * 1e3, "%.3g") + " ms" : num(s, "%.3g") + " s"; };
    for (const TimingRow& t : r.timing)
        md << "| " << t.what << " | " << t.runs << " | " << t_ms(t.median_s) << " | " << t_ms(t.q1_s) << " | "
           << t_ms(t.q3_s) << " | " << t.note << " |\n";
    if (!r.notes.empty()) {
        md << "\n## Notes\n\n";
        for (const std::string& n : r.notes) md << "- " << n << "\n";
    }
    write_text_atomically(out_dir + "/gpucheck.md", md.str());
}

}  // namespace lt::gpucheck
