#include "app/workstation_data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/errors.h"

namespace lt {

namespace {

constexpr std::uintmax_t kMaxCsvBytes = 256u << 20;
constexpr std::size_t kMaxRows = 1000000;

std::vector<std::string> split_csv_line(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : line) {
        if (c == ',') {
            out.push_back(cur);
            cur.clear();
        } else if (c != '\r') {
            cur.push_back(c);
        }
    }
    out.push_back(cur);
    return out;
}

double parse_double(const std::string& s, bool allow_nan, const std::string& path, std::size_t line,
                    const std::string& column) {
    const auto fail = [&] {
        return InputError(path, "line " + std::to_string(line) + ": column " + column + ": '" + s + "' is not a " +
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
        throw InputError(path, "line " + std::to_string(line) + ": column " + column + ": '" + s +
                                   "' is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return int(v);
}

}  // namespace

bool TrackRow::tracked() const { return std::isfinite(u_px) && std::isfinite(v_px); }

std::vector<TrackRow> read_track_csv(const std::string& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read: " + ec.message());
    if (size > kMaxCsvBytes) throw InputError(path, "larger than 256 MiB; not a track.csv");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open for reading");

    static const char* kColumns[] = {"index",   "angle_deg", "u_px",    "v_px",    "cc_first",
                                     "cc_second", "status",  "first_x", "first_y", "first_w",
                                     "first_h", "second_x", "second_y", "second_w", "second_h"};
    std::string line;
    if (!std::getline(in, line)) throw InputError(path, "empty file (no header)");
    const auto header = split_csv_line(line);
    std::map<std::string, std::size_t> col;
    for (std::size_t i = 0; i < header.size(); ++i)
        if (!col.emplace(header[i], i).second) throw InputError(path, "header names column '" + header[i] + "' twice");
    for (const char* c : kColumns)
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

SeriesData::SeriesData(CbctGeometry geometry, std::vector<TrackRow> rows, std::vector<GroundTruthRow> truth,
                       double tolerance_mm)
    : geometry_(std::move(geometry)), rows_(std::move(rows)), tolerance_mm_(tolerance_mm) {
    if (rows_.empty()) throw UsageError("no tracking results to show");
    for (const TrackRow& r : rows_)
        if (std::size_t(r.index) >= geometry_.projections.size())
            throw UsageError("track.csv index " + std::to_string(r.index) + " is outside the geometry's " +
                             std::to_string(geometry_.projections.size()) + " projections (wrong --geometry?)");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    truth_u_.assign(rows_.size(), nan);
    truth_v_.assign(rows_.size(), nan);
    error_mm_.assign(rows_.size(), nan);
    std::map<int, const GroundTruthRow*> by_index;
    for (const auto& t : truth) by_index[t.index] = &t;
    have_truth_ = !truth.empty();
    for (std::size_t i = 0; i < rows_.size(); ++i) {
        auto it = by_index.find(rows_[i].index);
        if (it == by_index.end()) continue;
        truth_u_[i] = it->second->u_px;
        truth_v_[i] = it->second->v_px;
        compute_error(i);
    }
    std::vector<double> steps;
    for (std::size_t i = 1; i < rows_.size(); ++i) {
        const double dt = geometry_.projections[std::size_t(rows_[i].index)].time_s -
                          geometry_.projections[std::size_t(rows_[i - 1].index)].time_s;
        if (dt > 0 && std::isfinite(dt)) steps.push_back(dt);
    }
    if (!steps.empty()) {
        std::nth_element(steps.begin(), steps.begin() + std::ptrdiff_t(steps.size() / 2), steps.end());
        frame_interval_s_ = steps[steps.size() / 2];
    }
}

void SeriesData::compute_error(std::size_t i) {
    const double pu = geometry_.detector.pixel_u_mm, pv = geometry_.detector.pixel_v_mm, iso = geometry_.iso_scale();
    const TrackRow& r = rows_[i];
    if (!std::isfinite(truth_u_[i]) || r.pending()) {
        error_mm_[i] = std::numeric_limits<double>::quiet_NaN();
        return;
    }
    error_mm_[i] = r.tracked() ? std::hypot((r.u_px - truth_u_[i]) * pu, (r.v_px - truth_v_[i]) * pv) * iso
                               : std::numeric_limits<double>::infinity();
}

std::size_t SeriesData::position_of(int index) const {
    auto it = std::lower_bound(rows_.begin(), rows_.end(), index, [](const TrackRow& r, int k) { return r.index < k; });
    return (it != rows_.end() && it->index == index) ? std::size_t(it - rows_.begin()) : rows_.size();
}

std::size_t SeriesData::set_row(const TrackRow& row) {
    const std::size_t i = position_of(row.index);
    if (i == rows_.size()) return i;
    rows_[i] = row;
    compute_error(i);
    return i;
}

MissCounts SeriesData::counts(const Annotations& marks) const {
    MissCounts c;
    c.have_truth = have_truth_;
    for (std::size_t i = 0; i < rows_.size(); ++i) {
        if (rows_[i].pending()) continue;
        ++c.projections;
        const bool marked = marks.is_miss(rows_[i].index), automatic = automatic_miss(i);
        c.marked += marked;
        c.automatic += automatic;
        c.disagree += have_truth_ && (marked != automatic);
    }
    return c;
}

}  // namespace lt
