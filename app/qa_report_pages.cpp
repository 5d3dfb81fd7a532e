#include "app/qa_report_pages.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <map>

#include "app/format.h"
#include "app/plot/axis.h"
#include "app/plot/chart.h"
#include "core/sha256.h"

namespace lt {

namespace fs = std::filesystem;
using namespace plot;

namespace qa {
namespace {

std::string utc_now() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
    return buf;
}
bool trusted(const std::string& status) { return status == "ok" || status == "recovered"; }

Axis angle_x(const ReportSeries& s) {
    return Axis{s.angles.start_deg, s.angles.end_deg,
                s.angles.direction < 0 ? "gantry angle (deg, as the scan ran: decreasing)" : "gantry angle (deg, as the scan ran)"};
}
Axis time_x(const ReportSeries& s) {
    if (!s.have_times) return Axis{double(s.frame.front()), double(s.frame.back()) + 1e-9, "projection index (no times in the geometry)"};
    const Range r = finite_range({&s.time_s}, 0.0, 0.0);
    return Axis{r.lo, r.hi, "time since the first projection (s)"};
}

void page_header(cairo_t* cr, const ReportData& d, const std::string& title) {
    set_font(cr, Font::SansBold, 14);
    draw_text(cr, kM, kM + 6, title);
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.35);
    cairo_set_line_width(cr, 0.6);
    cairo_move_to(cr, kM, kM + 14), cairo_line_to(cr, kW - kM, kM + 14), cairo_stroke(cr);
}
// Key/value rows; values wrap. Returns the y below.
double kv_block(cairo_t* cr, double y, const std::string& heading, const std::vector<std::pair<std::string, std::string>>& kv,
                Font value_font = Font::Sans, double key_w = 110) {
    set_font(cr, Font::SansBold, 9.5);
    draw_text(cr, kM, y, heading);
    y += 13;
    for (const auto& [k, v] : kv) {
        set_font(cr, value_font, value_font == Font::Mono ? 6.6 : 8);
        const auto lines = wrap_text(cr, v, kCW - key_w);
        set_font(cr, Font::Sans, 8);
        draw_text(cr, kM + 6, y, k, 0.0, Rgb{0.3, 0.3, 0.35});
        set_font(cr, value_font, value_font == Font::Mono ? 6.6 : 8);
        for (const auto& l : lines) draw_text(cr, kM + key_w, y, l), y += 10;
        y += 1.5;
    }
    return y + 8;
}

std::string pct(double f) { return format_double("%.1f", 100.0 * f) + " %"; }
// ok / weak / missed per projection along the scan, three rows.
void status_strip(cairo_t* cr, const ReportData& d, Box box) {
    Chart c;
    c.title = "Per projection, along the scan";
    c.x = angle_x(d.s);
    c.y = Axis{0, 3, ""};
    const Frame f = chart_frame(c, box);
    const auto& rows = d.data->rows();
    const char* labels[3] = {"tracker", "physicist", "vs truth"};
    const double rh = f.area.h / 3;
    std::map<std::string, Rgb> used;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const double a = d.s.angles.unwrapped_deg[i];
        const double prev = i > 0 ? d.s.angles.unwrapped_deg[i - 1] : a, next = i + 1 < rows.size() ? d.s.angles.unwrapped_deg[i + 1] : a;
        double x0 = f.px(i > 0 ? (a + prev) / 2 : a), x1 = f.px(i + 1 < rows.size() ? (a + next) / 2 : a);
        if (x1 < x0) std::swap(x0, x1);
        if (x1 - x0 < 0.6) x0 -= 0.3, x1 += 0.3;
        auto cell = [&](int row, Rgb col, const std::string& name) {
            cairo_set_source_rgb(cr, col.r, col.g, col.b);
            cairo_rectangle(cr, x0, f.area.y + row * rh + 1, x1 - x0, rh - 2);
            cairo_fill(cr);
            used[name] = col;
        };
        const std::string& st = rows[i].status;
        if (trusted(st)) cell(0, colors::kOk, "ok / recovered");
        else if (st == "weak" || st == "no_tumor") cell(0, colors::kWeak, "weak / no tumour (untrusted)");
        else if (st == "pending") cell(0, Rgb{0.85, 0.85, 0.85}, "not tracked");
        else cell(0, colors::kMissed, "lost / missed");
        if (d.marks->is_miss(rows[i].index)) cell(1, colors::kMarked, "marked miss");
        else cell(1, Rgb{0.80, 0.90, 0.82}, "not marked");
        if (d.counts.have_truth) {
            if (d.data->automatic_miss(i)) cell(2, colors::kMissed, "error > tolerance");
            else if (std::isfinite(d.s.err[i])) cell(2, Rgb{0.15, 0.55, 0.60}, "within tolerance");
        }
    }
    set_font(cr, Font::SansBold, 9.5);
    draw_text(cr, f.area.x, box.y + 10, c.title);
    set_font(cr, Font::Sans, 7.5);
    for (int r = 0; r < 3; ++r) draw_text(cr, f.area.x - 4, f.area.y + (r + 0.5) * rh + 3, labels[r], 1.0);
    if (!d.counts.have_truth) draw_text(cr, f.area.x + 4, f.area.y + 2.5 * rh + 3, "no ground truth given", 0.0, colors::kGrey);
    double step = 1;
    const auto ticks = nice_ticks(c.x.from, c.x.to, 8, &step);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_set_line_width(cr, 0.5);
    cairo_rectangle(cr, f.area.x, f.area.y, f.area.w, f.area.h);
    cairo_stroke(cr);
    set_font(cr, Font::Sans, 7);
    for (double t : ticks) {
        cairo_move_to(cr, f.px(t), f.area.y + f.area.h), cairo_line_to(cr, f.px(t), f.area.y + f.area.h + 3), cairo_stroke(cr);
        draw_text(cr, f.px(t), f.area.y + f.area.h + 11, tick_label(t, step), 0.5);
    }
    set_font(cr, Font::Sans, 8);
    draw_text(cr, f.area.x + f.area.w / 2, f.area.y + f.area.h + 23, c.x.label, 0.5);
    // Legend of what was drawn, one line below the axis label.
    double x = f.area.x, y = f.area.y + f.area.h + 36;
    set_font(cr, Font::Sans, 7.5);
    for (const auto& [name, col] : used) {
        cairo_set_source_rgb(cr, col.r, col.g, col.b);
        cairo_rectangle(cr, x, y - 6, 9, 7);
        cairo_fill(cr);
        x += 12 + draw_text(cr, x + 12, y, name) + 10;
    }
}

// Lines of text wrapped into a column; returns the y below.
double paragraph(cairo_t* cr, double x, double y, double width, const std::string& text, Rgb c = colors::kText, double lh = 11) {
    for (const auto& l : wrap_text(cr, text, width)) draw_text(cr, x, y, l, 0.0, c), y += lh;
    return y;
}
Series line(std::string name, const std::vector<double>& x, const std::vector<double>& y, const std::vector<int>& frame, Rgb c,
            Mark m = Mark::Line, double w = 1.0) {
    Series s;
    s.name = std::move(name);
    s.x = x, s.y = y, s.frame = frame, s.color = c, s.mark = m, s.line_width = w;
    s.dot_size = 2.2;
    return s;
}
// Names only what the tiles show (no truth cross without truth).

}  // namespace

std::string jstr(const nlohmann::json& j, std::initializer_list<const char*> keys, const std::string& fallback) {
    const nlohmann::json* p = &j;
    for (const char* k : keys) {
        if (!p->is_object() || !p->contains(k)) return fallback;
        p = &(*p)[k];
    }
    if (p->is_string()) return p->get<std::string>().empty() ? fallback : p->get<std::string>();
    if (p->is_null()) return fallback;
    return p->dump();
}
void page_footer(cairo_t* cr, const ReportData& d, int page, int pages) {
    set_font(cr, Font::Sans, 7);
    draw_text(cr, kM, kH - 24, "lungtrack " LT_VERSION " QA report  |  patient " + d.patient + "  |  " + d.results_dir, 0.0,
              colors::kGrey);
    draw_text(cr, kW - kM, kH - 24, "page " + std::to_string(page + 1) + " of " + std::to_string(pages), 1.0, colors::kGrey);
}
void cover(cairo_t* cr, const ReportData& d) {
    set_font(cr, Font::SansBold, 20);
    draw_text(cr, kM, kM + 14, "Tumour tracking QA report");
    set_font(cr, Font::Sans, 9);
    draw_text(cr, kM, kM + 30, "markerless lung tumour tracking on CBCT projections (two-stage NCC)", 0.0, Rgb{0.3, 0.3, 0.35});
    draw_text(cr, kM, kM + 42, std::string("lungtrack ") + LT_VERSION + "  |  report made " + utc_now(), 0.0, Rgb{0.3, 0.3, 0.35});
    const nlohmann::json& s = d.summary;
    double y = kM + 66;
    y = kv_block(cr, y, "Case",
                 {{"patient ID", d.patient},
                  {"series", jstr(s, {"case", "series_description"}, "not recorded")},
                  {"scan date", jstr(s, {"case", "scan_date"}, "not recorded in the inputs")},
                  {"projections", std::to_string(d.data->size()) + " tracked of " + std::to_string(d.data->geometry().projections.size()) +
                                      " in the geometry, angles " + format_double("%.1f", d.s.angles.start_deg) + " to " +
                                      format_double("%.1f", d.s.angles.end_deg) + " deg"}});
    y = kv_block(cr, y, "Software and commands",
                 {{"tracked by", "lungtrack " + jstr(s, {"software", "version"}, "(version not recorded)")},
                  {"reported by", std::string("lungtrack ") + LT_VERSION},
                  {"track command", jstr(s, {"command"}, "not recorded (results from an older lungtrack)")},
                  {"report command", d.command}},
                 Font::Mono);
    std::vector<std::pair<std::string, std::string>> inputs;
    if (s.contains("inputs") && s["inputs"].is_object())
        for (const auto& [k, e] : s["inputs"].items())
            inputs.push_back({k, jstr(e, {"path"}, "?") + "\nsha256 " + jstr(e, {"sha256"}, "?")});
    // What this report read where it is not the recorded file (given again on its command line).
    for (const auto& [name, path] : d.used_inputs) {
        const std::string abs = fs::absolute(path).lexically_normal().string();
        if (abs != jstr(s, {"inputs", name.c_str(), "path"}, ""))
            inputs.push_back({name + " (report)", abs + "\nsha256 " + sha256_of_path(path)});
    }
    for (const char* f : {"track.csv", "annotations.json"}) {
        const fs::path p = fs::path(d.results_dir) / f;
        inputs.push_back({f, fs::exists(p) ? p.string() + "\nsha256 " + sha256_of_path(p.string()) : p.string() + " (absent)"});
    }
    y = kv_block(cr, y, "Inputs (SHA-256)", inputs, Font::Mono, 100);
    std::vector<std::pair<std::string, std::string>> settings;
    const nlohmann::json& st = s.contains("settings") ? s["settings"] : s.contains("options") ? s["options"] : nlohmann::json::object();
    std::string line;
    for (const auto& [k, v] : st.items()) line += (line.empty() ? "" : ",  ") + k + " " + (v.is_string() ? v.get<std::string>() : v.dump());
    settings.push_back({"tracker", line.empty() ? "not recorded" : line});
    settings.push_back({"backend", jstr(s, {"backend"}, "not recorded")});
    settings.push_back({"device", jstr(s, {"device"}, "not recorded")});
    settings.push_back({"miss tolerance", format_double("%.1f", d.tolerance_mm) + " mm at the isocentre (automatic misses)"});
    y = kv_block(cr, y, "Settings, backend and device", settings);
    std::vector<std::pair<std::string, std::string>> res = {
        {"marked misses", std::to_string(d.counts.marked) + " of " + std::to_string(d.counts.projections) + "  ->  success " +
                              pct(d.counts.success_rate())}};
    if (d.counts.have_truth)
        res.push_back({"vs ground truth", std::to_string(d.counts.automatic) + " misses (> " + format_double("%.1f", d.tolerance_mm) +
                                              " mm)  ->  success " + pct(d.counts.automatic_success_rate())});
    y = kv_block(cr, y, "Result", res);
    if (!d.warnings.empty()) {
        set_font(cr, Font::SansBold, 9.5);
        draw_text(cr, kM, y, "Warnings", 0.0, colors::kMarked);
        y += 13;
        set_font(cr, Font::Sans, 8);
        for (const auto& w : d.warnings)
            for (const auto& l : wrap_text(cr, w, kCW - 10)) draw_text(cr, kM + 6, y, l, 0.0, colors::kMarked), y += 10;
    }
}
void success_page(cairo_t* cr, const ReportData& d) {
    page_header(cr, d, "Success rate");
    const double y = kM + 40, col = kCW / 2 - 10;
    set_font(cr, Font::SansBold, 26);
    draw_text(cr, kM, y + 12, pct(d.counts.success_rate()));
    set_font(cr, Font::Sans, 9);
    double yl = paragraph(cr, kM, y + 28, col,
                          "of the projections not marked as a miss by the physicist (" +
                              std::to_string(d.counts.projections - d.counts.marked) + " of " + std::to_string(d.counts.projections) +
                              "; " + std::to_string(d.counts.marked) + " marked)");
    double yr = y + 28;
    const double xr = kM + kCW / 2 + 10;
    if (d.counts.have_truth) {
        set_font(cr, Font::SansBold, 26);
        draw_text(cr, xr, y + 12, pct(d.counts.automatic_success_rate()));
        set_font(cr, Font::Sans, 9);
        yr = paragraph(cr, xr, yr, col,
                       "within " + format_double("%.1f", d.tolerance_mm) + " mm of the ground truth at the isocentre (" +
                           std::to_string(d.counts.automatic) + " automatic misses; marks and truth disagree on " +
                           std::to_string(d.counts.disagree) + ")");
    } else {
        set_font(cr, Font::Sans, 9);
        yr = paragraph(cr, xr, y + 12, col, "no ground truth given: automatic misses not scored", colors::kGrey);
    }
    double yy = std::max(yl, yr) + 10;
    std::map<std::string, int> st;
    for (const TrackRow& r : d.data->rows()) ++st[r.status];
    std::string line = "tracker status:";
    for (const auto& [k, n] : st) line += "  " + k + " " + std::to_string(n);
    set_font(cr, Font::Sans, 9);
    yy = paragraph(cr, kM, yy, kCW, line + "   (only ok and recovered are trusted positions)");
    if (d.summary.contains("groundtruth") && d.summary["groundtruth"].is_object()) {
        const auto& g = d.summary["groundtruth"];
        auto num = [&](const char* k, double scale, const char* unit) {
            return g.contains(k) && g[k].is_number() ? format_double("%.1f", scale * g[k].get<double>()) + unit : std::string("-");
        };
        yy = paragraph(cr, kM, yy, kCW,
                       "error at the isocentre (tracker run): within 1 / 2 / 3 mm " + num("within_1mm", 100, " %") + " / " +
                           num("within_2mm", 100, " %") + " / " + num("within_3mm", 100, " %") + ",  median " +
                           num("median_mm", 1, " mm") + ",  95th percentile " + num("p95_mm", 1, " mm"));
    }
    status_strip(cr, d, Box{kM, yy + 10, kCW, 150});
    yy += 200;
    // The marked misses with their notes, as the physicist left them.
    set_font(cr, Font::SansBold, 9.5);
    draw_text(cr, kM, yy, "Marked misses (" + std::to_string(d.counts.marked) + ")");
    yy += 13;
    set_font(cr, Font::SansBold, 7.5);
    const double cx[5] = {kM + 4, kM + 44, kM + 100, kM + 150, kM + 200};
    const char* head[5] = {"index", "angle (deg)", "status", "error (mm)", "note"};
    for (int k = 0; k < 5; ++k) draw_text(cr, cx[k], yy, head[k]);
    yy += 10;
    set_font(cr, Font::Sans, 7.5);
    std::size_t shown = 0;
    for (std::size_t i = 0; i < d.data->size(); ++i) {
        const TrackRow& r = d.data->rows()[i];
        if (!d.marks->is_miss(r.index)) continue;
        if (yy > kH - kM - 30) {
            draw_text(cr, cx[0], yy, "... and " + std::to_string(d.counts.marked - shown) + " more on the contact sheet", 0.0, colors::kGrey);
            break;
        }
        const double e = d.s.err[i];
        draw_text(cr, cx[0], yy, std::to_string(r.index));
        draw_text(cr, cx[1], yy, format_double("%.2f", r.angle_deg));
        draw_text(cr, cx[2], yy, r.status);
        draw_text(cr, cx[3], yy, std::isfinite(e) ? format_double("%.2f", e) : std::isinf(e) ? "untracked" : "-");
        const auto lines = wrap_text(cr, d.marks->note(r.index).empty() ? "-" : d.marks->note(r.index), kW - kM - cx[4]);
        for (const auto& l : lines) draw_text(cr, cx[4], yy, l), yy += 9;
        ++shown;
    }
    if (d.counts.marked == 0) draw_text(cr, cx[0], yy, "none", 0.0, colors::kGrey);
}
void positions_page(cairo_t* cr, const ReportData& d, bool against_angle) {
    page_header(cr, d, std::string("Tumour position against ") + (against_angle ? "gantry angle" : "time"));
    const double h = (kH - 2 * kM - 60) / 2;
    draw_chart(cr, position_chart(d.s, true, against_angle), Box{kM, kM + 28, kCW, h});
    draw_chart(cr, position_chart(d.s, false, against_angle), Box{kM, kM + 40 + h, kCW, h});
}

void cc_page(cairo_t* cr, const ReportData& d) {
    page_header(cr, d, "Correlation peaks against gantry angle");
    const double h = (kH - 2 * kM - 60) / 2;
    for (int k = 0; k < 2; ++k) {
        Chart c;
        c.title = k == 0 ? "first search: matching window on the anatomy (CC1)" : "second search: tumour template (CC2)";
        c.x = angle_x(d.s);
        c.y = Axis{-0.2, 1.05, k == 0 ? "CC1 (NCC peak)" : "CC2 (NCC peak)"};
        c.max_join_dx = 90.0;
        c.series.push_back(line(k == 0 ? "CC1" : "CC2", d.s.angles.unwrapped_deg, k == 0 ? d.s.cc1 : d.s.cc2, d.s.frame,
                                k == 0 ? colors::kTracked : Rgb{0.1, 0.5, 0.6}, Mark::LineAndDots, 0.6));
        const double t = k == 0 ? d.recover_cc : d.weak_cc;
        if (std::isfinite(t))
            c.lines.push_back(RefLine{t, false,
                                      k == 0 ? "recover below " + format_double("%.2f", t) + " (full search)"
                                             : "weak below " + format_double("%.2f", t),
                                      colors::kThreshold});
        draw_chart(cr, c, Box{kM, kM + 28 + k * (h + 12), kCW, h});
    }
}

void error_page(cairo_t* cr, const ReportData& d) {
    page_header(cr, d, "Tracking error against the ground truth");
    std::vector<double> finite;
    std::size_t untracked = 0;
    for (double e : d.s.err) {
        if (std::isfinite(e)) finite.push_back(e);
        else if (std::isinf(e)) ++untracked;
    }
    const double hi = finite.empty() ? 1.0 : std::max(d.tolerance_mm * 1.5, *std::max_element(finite.begin(), finite.end()));
    double step = 1;
    (void)nice_ticks(0, hi, 20, &step);
    const int nb = std::max(1, int(std::ceil(hi / step)));
    std::vector<double> cx(static_cast<std::size_t>(nb)), cnt(static_cast<std::size_t>(nb), 0.0);
    for (int b = 0; b < nb; ++b) cx[std::size_t(b)] = (b + 0.5) * step;
    for (double e : finite) cnt[std::size_t(std::min(nb - 1, int(e / step)))] += 1;
    Chart c;
    c.title = "error histogram (" + std::to_string(finite.size()) + " scored" +
              (untracked ? ", " + std::to_string(untracked) + " untracked not shown" : std::string()) + ")";
    c.x = Axis{0, nb * step, "error at the isocentre (mm), bins of " + format_double("%g", step) + " mm"};
    const double top = cnt.empty() ? 1 : *std::max_element(cnt.begin(), cnt.end());
    c.y = Axis{0, std::max(1.0, top * 1.12), "projections"};
    Series bars = line("projections per bin", cx, cnt, {}, colors::kTracked, Mark::Bars);
    bars.bar_width = step;
    c.series.push_back(bars);
    c.lines.push_back(RefLine{d.tolerance_mm, true, "tolerance " + format_double("%.1f", d.tolerance_mm) + " mm", colors::kMarked});
    if (!finite.empty()) {
        std::vector<double> s = finite;
        std::sort(s.begin(), s.end());
        const double med = s[s.size() / 2], p95 = s[std::min(s.size() - 1, std::size_t(0.95 * double(s.size() - 1) + 0.5))];
        c.lines.push_back(RefLine{med, true, "median " + format_double("%.2f", med) + " mm", colors::kTruth});
        c.lines.push_back(RefLine{p95, true, "95th pct " + format_double("%.2f", p95) + " mm", colors::kThreshold});
    }
    const double h = (kH - 2 * kM - 60) / 2;
    draw_chart(cr, c, Box{kM, kM + 28, kCW, h});
    Chart e;
    e.title = "error against gantry angle";
    e.x = angle_x(d.s);
    e.y = Axis{0, hi * 1.05, "error (mm)"};
    e.max_join_dx = 90.0;
    e.series.push_back(line("error", d.s.angles.unwrapped_deg, d.s.err, d.s.frame, colors::kTracked, Mark::LineAndDots, 0.6));
    e.lines.push_back(RefLine{d.tolerance_mm, false, "tolerance", colors::kMarked});
    draw_chart(cr, e, Box{kM, kM + 40 + h, kCW, h});
}

void contact_sheet(cairo_t* cr, const ReportData& d, std::size_t first, std::size_t count, double x0, double y0, double width) {
    const double gap = 8, tw = (width - (kSheetCols - 1) * gap) / kSheetCols, th = tw + 44;
    const auto& rows = d.data->rows();
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = d.sheet[first + k];
        const TrackRow& r = rows[i];
        const double x = x0 + double(k % kSheetCols) * (tw + gap), y = y0 + double(k / kSheetCols) * (th + gap);
        cairo_surface_t* img = d.tiles[first + k];
        const RectI crop = d.tile_crop[first + k];
        const double z = tw / double(std::max(crop.w, 1));
        cairo_save(cr);
        cairo_rectangle(cr, x, y, tw, tw);
        cairo_clip(cr);
        cairo_translate(cr, x, y);
        cairo_scale(cr, z, z);
        cairo_set_source_surface(cr, img, 0, 0);
        cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
        cairo_paint(cr);
        auto box = [&](const RectI& b, Rgb c) {
            if (b.empty()) return;
            cairo_set_source_rgb(cr, c.r, c.g, c.b);
            cairo_set_line_width(cr, 1.2 / z);
            cairo_rectangle(cr, b.x - crop.x, b.y - crop.y, b.w, b.h);
            cairo_stroke(cr);
        };
        auto cross = [&](double u, double v, Rgb c) {
            if (!std::isfinite(u) || !std::isfinite(v)) return;
            const double px = u - crop.x + 0.5, py = v - crop.y + 0.5, arm = 4 / z;
            cairo_set_source_rgb(cr, c.r, c.g, c.b);
            cairo_set_line_width(cr, 1.2 / z);
            cairo_move_to(cr, px - arm, py), cairo_line_to(cr, px + arm, py);
            cairo_move_to(cr, px, py - arm), cairo_line_to(cr, px, py + arm);
            cairo_stroke(cr);
        };
        box(r.first, Rgb{0, 0.75, 1});
        box(r.second, Rgb{1, 0.82, 0});
        cross(d.s.tu[i], d.s.tv[i], Rgb{0.2, 0.95, 0.3});
        cross(r.u_px, r.v_px, Rgb{1, 0.2, 0.2});
        cairo_restore(cr);
        const bool marked = d.marks->is_miss(r.index), autom = d.data->automatic_miss(i);
        set_font(cr, Font::SansBold, 7);
        double ty = y + tw + 9;
        draw_text(cr, x, ty, "#" + std::to_string(r.index) + "  " + format_double("%.1f", r.angle_deg) + " deg  " + r.status, 0.0);
        draw_text(cr, x + tw, ty, marked && autom ? "marked + auto" : marked ? "marked" : "automatic", 1.0,
                  marked ? colors::kMarked : colors::kAuto);
        ty += 9;
        set_font(cr, Font::Sans, 6.5);
        const double e = d.s.err[i];
        draw_text(cr, x, ty, "cc1 " + format_double("%.2f", r.cc_first) + "  cc2 " + format_double("%.2f", r.cc_second) +
                                 (std::isfinite(e) ? "  err " + format_double("%.1f", e) + " mm" : std::isinf(e) ? "  untracked" : ""));
        const std::string note = d.marks->note(r.index);
        if (!note.empty()) {
            set_font(cr, Font::Sans, 6.5);
            auto lines = wrap_text(cr, "note: " + note, tw);
            if (lines.size() > 3) lines.resize(3), lines.back() += " ...";
            for (const auto& l : lines) ty += 8, draw_text(cr, x, ty, l, 0.0, Rgb{0.2, 0.2, 0.45});
        }
    }
}
void sheet_legend(cairo_t* cr, double y, bool truth) {
    set_font(cr, Font::Sans, 8);
    draw_text(cr, kM, y, std::string("cyan: matching window as found;  yellow: tumour box;  red cross: tracked centroid") +
                             (truth ? ";  green cross: truth" : ""));
}

void sheet_page(cairo_t* cr, const ReportData& d, std::size_t first, std::size_t count) {
    page_header(cr, d, "Misses: contact sheet (" + std::to_string(first + 1) + "-" + std::to_string(first + count) + " of " +
                           std::to_string(d.sheet.size()) + ")");
    sheet_legend(cr, kM + 28, d.s.have_truth);
    contact_sheet(cr, d, first, count, kM, kM + 38, kCW);
}

void empty_sheet_page(cairo_t* cr, const ReportData& d) {
    page_header(cr, d, "Misses: contact sheet");
    set_font(cr, Font::Sans, 10);
    draw_text(cr, kM, kM + 40, "No projection is marked as a miss" + std::string(d.counts.have_truth ? " or off the truth." : "."));
}

void motion_page(cairo_t* cr, const ReportData& d) {
    page_header(cr, d, "3D tumour motion (CT patient coordinates, LPS)");
    double y = kM + 34;
    const nlohmann::json m = d.summary.contains("motion3d") ? d.summary["motion3d"] : nlohmann::json::object();
    if (m.is_object() && !m.empty()) {
        auto vec = [&](const char* k) {
            if (!m.contains(k) || !m[k].is_array()) return std::string("-");
            std::string s;
            for (const auto& v : m[k]) {
                if (!s.empty()) s += ", ";
                if (v.is_number()) s += format_double("%.2f", v.get<double>());
                else if (v.is_array()) {
                    std::string t;
                    for (const auto& w : v) t += (t.empty() ? "" : " .. ") + (w.is_number() ? format_double("%.2f", w.get<double>()) : std::string("-"));
                    s += "[" + t + "]";
                } else s += "-";
            }
            return s;
        };
        std::vector<std::pair<std::string, std::string>> kv = {
            {"method", jstr(m, {"method"}, "-")},
            {"frames used", jstr(m, {"frames_used"}, "-") + (m.value("time_ordered", true) ? "" : "  (frames not in time order)")},
            {"mean (x, y, z) mm", vec("mean_mm")},
            {"planned centroid mm", vec("planned_centroid_mm")},
            {"offset mm", vec("offset_mm") + "   (mean - planned)"},
            {"sd (LR, AP, SI) mm", vec("sd_mm")},
            {"5-95 % range mm", vec("range_5_95_mm") + "   (LR, AP, SI)"},
            {"mean uncertainty mm", vec("mean_uncertainty_mm")},
            {"correlation", vec("correlation") + "   (rows LR, AP, SI)"}};
        y = kv_block(cr, y, "Summary (summary.json motion3d)", kv, Font::Sans, 120);
    } else {
        set_font(cr, Font::Sans, 9);
        draw_text(cr, kM, y, "summary.json has no motion3d block; the plot below is from trajectory3d.csv alone.", 0.0, colors::kGrey);
        y += 18;
    }
    if (d.motion.empty()) return;
    std::vector<double> t, x, yy, z;
    std::vector<int> fr;
    for (const Motion3dRow& r : d.motion)
        t.push_back(r.time_s), x.push_back(r.x_mm), yy.push_back(r.y_mm), z.push_back(r.z_mm), fr.push_back(r.index);
    const double h = (kH - kM - 40 - y) / 3 - 6;
    const char* names[3] = {"x (LR, +left) mm", "y (AP, +posterior) mm", "z (SI, +superior) mm"};
    const std::vector<double>* vals[3] = {&x, &yy, &z};
    // The synth truth's 3D centroid beside it (groundtruth.csv x/y/z, absent columns read as 0).
    std::vector<double> tt, tx, ty, tz;
    std::vector<int> tf;
    bool truth3d = false;
    for (const GroundTruthRow& g : d.truth) {
        tt.push_back(g.time_s), tx.push_back(g.tumor_mm.x), ty.push_back(g.tumor_mm.y), tz.push_back(g.tumor_mm.z);
        tf.push_back(g.index);
        truth3d = truth3d || g.tumor_mm != glm::dvec3(0.0);
    }
    const std::vector<double>* truth_vals[3] = {&tx, &ty, &tz};
    const Range tr = truth3d ? finite_range({&t, &tt}, 0.0, 0.0) : finite_range({&t}, 0.0, 0.0);
    for (int k = 0; k < 3; ++k) {
        Chart c;
        c.title = std::string(k == 0 ? "left-right" : k == 1 ? "anterior-posterior" : "superior-inferior") + " position against time";
        c.x = Axis{tr.lo, tr.hi > tr.lo ? tr.hi : tr.lo + 1, "time (s)"};
        const Range r = truth3d ? finite_range({vals[k], truth_vals[k]}, 0.08, 0.5) : finite_range({vals[k]}, 0.08, 0.5);
        c.y = Axis{r.lo, r.hi, names[k]};
        if (truth3d) c.series.push_back(line("truth", tt, *truth_vals[k], tf, colors::kTruth, Mark::Line, 1.6));
        c.series.push_back(line("3D estimate", t, *vals[k], fr, colors::kTracked, Mark::Line, 0.9));
        draw_chart(cr, c, Box{kM, y + k * (h + 6), kCW, h});
    }
}

}  // namespace qa

using namespace qa;


// u or v against x (time or unwrapped angle): truth beside tracked, untrusted positions apart.
Chart position_chart(const ReportSeries& d, bool u_axis, bool against_angle) {
    Chart c;
    c.title = std::string(u_axis ? "u (detector column)" : "v (detector row)") + " against " + (against_angle ? "gantry angle" : "time");
    c.x = against_angle ? angle_x(d) : time_x(d);
    const auto& x = against_angle ? d.angles.unwrapped_deg : d.have_times ? d.time_s : std::vector<double>(d.frame.begin(), d.frame.end());
    const auto& y = u_axis ? d.u : d.v;
    const auto& ty = u_axis ? d.tu : d.tv;
    const auto& wy = u_axis ? d.u_weak : d.v_weak;
    const Range r = finite_range({&y, &ty, &wy}, 0.06, 1.0);
    c.y = Axis{r.lo, r.hi, std::string(u_axis ? "u" : "v") + " (px)"};
    c.max_join_dx = against_angle ? 90.0 : INFINITY;
    if (d.have_truth) c.series.push_back(line("truth", x, ty, d.frame, colors::kTruth, Mark::Line, 1.6));
    c.series.push_back(line("tracked (ok, recovered)", x, y, d.frame, colors::kTracked, Mark::LineAndDots, 0.6));
    c.series.push_back(line("untrusted (weak, no tumour)", x, wy, d.frame, colors::kWeak, Mark::Dots));
    return c;
}

ReportSeries report_series(const SeriesData& data) {
    ReportSeries r;
    std::vector<double> raw_angles;
    const CbctGeometry& geometry = data.geometry();
    const double t0 = geometry.projections.empty() ? 0.0 : geometry.projections.front().time_s;
    for (std::size_t i = 0; i < data.size(); ++i) {
        const TrackRow& row = data.rows()[i];
        raw_angles.push_back(row.angle_deg);
        r.frame.push_back(row.index);
        r.time_s.push_back(std::size_t(row.index) < geometry.projections.size() ? geometry.projections[std::size_t(row.index)].time_s - t0 : NAN);
        const bool ok = trusted(row.status) && row.tracked(), untrusted = !trusted(row.status) && row.tracked();
        r.u.push_back(ok ? row.u_px : NAN), r.v.push_back(ok ? row.v_px : NAN);
        r.u_weak.push_back(untrusted ? row.u_px : NAN), r.v_weak.push_back(untrusted ? row.v_px : NAN);
        r.tu.push_back(data.truth_u(i)), r.tv.push_back(data.truth_v(i));
        r.cc1.push_back(row.pending() ? NAN : row.cc_first), r.cc2.push_back(row.pending() ? NAN : row.cc_second);
        r.err.push_back(data.error_mm(i));
    }
    for (std::size_t i = 1; i < r.time_s.size(); ++i) r.have_times |= r.time_s[i] != r.time_s[0];
    r.angles = angle_axis(raw_angles);
    r.have_truth = data.have_truth();
    return r;
}


}  // namespace lt
