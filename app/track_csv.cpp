#include "app/track_csv.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"
#include "io/csv.h"
#include "tracking/metrics.h"

namespace lt {

std::string csv_number(double v, int digits) {
    if (std::isnan(v)) return "nan";
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

std::string track_status_name(TrackStatus s) {
    switch (s) {
        case TrackStatus::Ok: return "ok";
        case TrackStatus::Recovered: return "recovered";
        case TrackStatus::Weak: return "weak";
        case TrackStatus::Lost: return "lost";
        case TrackStatus::NoTumor: return "no_tumor";
    }
    return "weak";
}

TrackStatus parse_track_status(const std::string& text) {
    for (TrackStatus s : {TrackStatus::Ok, TrackStatus::Recovered, TrackStatus::Weak, TrackStatus::Lost, TrackStatus::NoTumor})
        if (text == track_status_name(s)) return s;
    return TrackStatus::Weak;
}

bool TrackRow::tracked() const { return std::isfinite(u_px) && std::isfinite(v_px); }

namespace {
// The DESIGN.md fields, shared by the row and the tracker's result.
template <class To, class From>
To with_design_fields(const From& r) {
    To t;
    t.index = decltype(t.index)(r.index);
    t.angle_deg = r.angle_deg;
    t.u_px = r.u_px;
    t.v_px = r.v_px;
    t.cc_first = r.cc_first;
    t.cc_second = r.cc_second;
    t.first = r.first;
    t.second = r.second;
    return t;
}
}  // namespace

TrackRow to_track_row(const TrackResult& r) {
    TrackRow t = with_design_fields<TrackRow>(r);
    t.status = track_status_name(r.status);
    return t;
}
TrackResult to_track_result(const TrackRow& r) {
    TrackResult t = with_design_fields<TrackResult>(r);
    t.status = parse_track_status(r.status);
    return t;
}

std::vector<TruthPoint> match_truth(const std::string& path, const std::vector<GroundTruthRow>& rows,
                                    const CbctGeometry& g) {
    if (rows.size() != g.projections.size())
        throw InputError(path, std::to_string(rows.size()) + " rows for " + std::to_string(g.projections.size()) +
                                   " projections in the geometry");
    std::vector<TruthPoint> truth(rows.size());
    std::vector<bool> seen(rows.size(), false);
    for (const GroundTruthRow& r : rows) {
        if (r.index < 0 || std::size_t(r.index) >= rows.size() || seen[std::size_t(r.index)])
            throw InputError(path, "index " + std::to_string(r.index) + " is out of range or repeated");
        const double da = std::remainder(r.angle_deg - g.projections[std::size_t(r.index)].angle_deg, 360.0);
        if (!(std::abs(da) < 1e-3))
            throw InputError(path, "row " + std::to_string(r.index) + ": angle " + csv_number(r.angle_deg, 3) +
                                       " deg does not match the geometry's " +
                                       csv_number(g.projections[std::size_t(r.index)].angle_deg, 3));
        if (!(std::isfinite(r.u_px) && std::isfinite(r.v_px)))
            throw InputError(path, "row " + std::to_string(r.index) + ": non-finite position");
        seen[std::size_t(r.index)] = true;
        truth[std::size_t(r.index)] = TruthPoint{true, r.u_px, r.v_px};
    }
    return truth;
}

namespace {

template <std::size_t N>
std::string header_line(const std::array<const char*, N>& names) {
    std::string s;
    for (const char* n : names) s += (s.empty() ? "" : ",") + std::string(n);
    return s;
}

// The DESIGN.md columns of one row (no newline): every writer's first columns.
void design_columns(std::ostream& o, const TrackRow& r) {
    o << r.index << ',' << csv_number(r.angle_deg, 4) << ',' << csv_number(r.u_px, 4) << ',' << csv_number(r.v_px, 4)
      << ',' << csv_number(r.cc_first, 6) << ',' << csv_number(r.cc_second, 6) << ',' << r.status;
    for (const RectI& q : {r.first, r.second}) o << ',' << q.x << ',' << q.y << ',' << q.w << ',' << q.h;
}

std::string csv_row(const TrackResult& r, const TruthPoint* truth, const CbctGeometry& g) {
    std::ostringstream o;
    auto rect = [&](const RectI& q) { o << ',' << q.x << ',' << q.y << ',' << q.w << ',' << q.h; };
    design_columns(o, to_track_row(r));
    o << ',' << r.window_choice << ',' << csv_number(r.window_score, 6) << ',' << (r.full_search ? 1 : 0) << ','
      << csv_number(r.second_peak_first, 6) << ',' << csv_number(r.anatomy_shift_px.x) << ',' << csv_number(r.anatomy_shift_px.y) << ','
      << csv_number(r.tumor_shift_px.x) << ',' << csv_number(r.tumor_shift_px.y);
    rect(r.window_drr);
    rect(r.tumor_box);
    if (truth) {
        const double e = error_at_iso_mm(g, r.u_px, r.v_px, truth->u_px, truth->v_px);
        o << ',' << csv_number(truth->u_px) << ',' << csv_number(truth->v_px) << ',' << (std::isfinite(e) ? csv_number(e) : "inf");
    }
    o << '\n';
    return o.str();
}

}  // namespace

std::string track_csv(const std::vector<TrackResult>& results, const std::vector<TruthPoint>& truth,
                      const CbctGeometry& g) {
    std::string csv = header_line(kTrackCsvColumns) + ',' + header_line(kTrackCsvDiagnostics);
    if (!truth.empty()) csv += ',' + header_line(kTrackCsvTruth);
    csv += '\n';
    for (const TrackResult& r : results)
        csv += csv_row(r, truth.empty() || r.index >= truth.size() ? nullptr : &truth[r.index], g);
    return csv;
}

void write_track_csv_minimal(const std::string& path, const std::vector<TrackRow>& rows) {
    std::ostringstream o;
    o << header_line(kTrackCsvColumns) << '\n';
    for (const TrackRow& r : rows) {
        design_columns(o, r);
        o << '\n';
    }
    write_text_atomically(path, o.str());
}

namespace {

constexpr std::uintmax_t kMaxCsvBytes = 256u << 20;
constexpr std::size_t kMaxRows = 1000000;

double parse_double(const std::string& s, bool allow_nan, const std::string& path, std::size_t line,
                    const std::string& column) {
    const auto fail = [&] {
        return InputError(path, "line " + std::to_string(line) + ": column " + column + ": '" + excerpt(s) + "' is not a " +
                                    (allow_nan ? "number" : "finite number"));
    };
    if (s.empty()) throw fail();
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size()) throw fail();
    if (std::isnan(v) && allow_nan) return v;
    if (!std::isfinite(v)) throw fail();
    return v;
}

int parse_int(const std::string& s, int lo, int hi, const std::string& path, std::size_t line, const std::string& column) {
    const double v = parse_double(s, false, path, line, column);
    if (v != std::floor(v) || v < lo || v > hi)
        throw InputError(path, "line " + std::to_string(line) + ": column " + column + ": '" + excerpt(s) +
                                   "' is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return int(v);
}

}  // namespace

std::vector<TrackRow> read_track_csv(const std::string& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read: " + ec.message());
    if (size > kMaxCsvBytes) throw InputError(path, "larger than 256 MiB; not a track.csv");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open for reading");

    std::string line;
    if (!std::getline(in, line)) throw InputError(path, "empty file (no header)");
    const auto header = split_csv_line(line);
    std::map<std::string, std::size_t> col;
    for (std::size_t i = 0; i < header.size(); ++i)
        if (!col.emplace(header[i], i).second) throw InputError(path, "header names column '" + excerpt(header[i]) + "' twice");
    for (const char* c : kTrackCsvColumns)
        if (!col.count(c)) throw InputError(path, std::string("header lacks column '") + c + "'");

    std::vector<TrackRow> rows;
    std::set<int> seen;
    std::size_t line_no = 1;
    constexpr int kMaxPx = 1 << 20;
    while (std::getline(in, line)) {
        ++line_no;
        if (line.empty() || line == "\r") continue;
        if (rows.size() >= kMaxRows) throw InputError(path, "more than 1000000 rows");
        const auto f = split_csv_line(line);
        if (f.size() != header.size())
            throw InputError(path, "line " + std::to_string(line_no) + ": " + std::to_string(f.size()) + " fields, header has " +
                                       std::to_string(header.size()));
        auto get = [&](const char* c) -> const std::string& { return f[col.at(c)]; };
        TrackRow r;
        r.index = parse_int(get("index"), 0, int(kMaxRows), path, line_no, "index");
        r.angle_deg = parse_double(get("angle_deg"), false, path, line_no, "angle_deg");
        r.u_px = parse_double(get("u_px"), true, path, line_no, "u_px");
        r.v_px = parse_double(get("v_px"), true, path, line_no, "v_px");
        r.cc_first = parse_double(get("cc_first"), true, path, line_no, "cc_first");
        r.cc_second = parse_double(get("cc_second"), true, path, line_no, "cc_second");
        r.status = get("status");
        r.first = RectI{parse_int(get("first_x"), -kMaxPx, kMaxPx, path, line_no, "first_x"),
                        parse_int(get("first_y"), -kMaxPx, kMaxPx, path, line_no, "first_y"),
                        parse_int(get("first_w"), 0, kMaxPx, path, line_no, "first_w"),
                        parse_int(get("first_h"), 0, kMaxPx, path, line_no, "first_h")};
        r.second = RectI{parse_int(get("second_x"), -kMaxPx, kMaxPx, path, line_no, "second_x"),
                         parse_int(get("second_y"), -kMaxPx, kMaxPx, path, line_no, "second_y"),
                         parse_int(get("second_w"), 0, kMaxPx, path, line_no, "second_w"),
                         parse_int(get("second_h"), 0, kMaxPx, path, line_no, "second_h")};
        if (!seen.insert(r.index).second)
            throw InputError(path, "line " + std::to_string(line_no) + ": index " + std::to_string(r.index) + " repeated");
        rows.push_back(std::move(r));
    }
    if (rows.empty()) throw InputError(path, "no result rows");
    std::sort(rows.begin(), rows.end(), [](const TrackRow& a, const TrackRow& b) { return a.index < b.index; });
    return rows;
}

}  // namespace lt
