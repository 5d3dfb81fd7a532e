// groundtruth.csv: header line, then one row per projection; columns in any order.
#include "io/groundtruth.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"
#include "io/csv.h"

namespace lt {

namespace {

constexpr std::size_t kMaxRows = 1 << 22;

}  // namespace

std::vector<GroundTruthRow> read_groundtruth_csv(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "cannot open file (missing or not a regular file)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open file");
    std::string line;
    if (!std::getline(in, line)) throw InputError(path, "empty file (no header line)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);  // UTF-8 BOM
    const auto header = split_csv_line(line);
    std::map<std::string, std::size_t> col;
    for (std::size_t c = 0; c < header.size(); ++c) {
        if (header[c].empty()) throw InputError(path, "line 1: empty column name");
        if (!col.emplace(header[c], c).second) throw InputError(path, "line 1: column '" + excerpt(header[c]) + "' appears twice");
    }
    for (const char* req : {"index", "angle_deg", "u_px", "v_px"})
        if (!col.count(req)) throw InputError(path, std::string("line 1: missing required column '") + req + "'");

    std::vector<GroundTruthRow> rows;
    std::size_t line_no = 1;
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.find_first_not_of(" \t") == std::string::npos) continue;  // blank lines (e.g. at the end)
        if (rows.size() >= kMaxRows) throw InputError(path, "absurd number of rows");
        const auto f = split_csv_line(line);
        const std::string where = "line " + std::to_string(line_no) + ": ";
        if (f.size() != header.size())
            throw InputError(path, where + std::to_string(f.size()) + " fields, header has " + std::to_string(header.size()));
        auto num = [&](const char* name, double fallback) {
            auto it = col.find(name);
            if (it == col.end()) return fallback;
            const std::string& s = f[it->second];
            double v = 0.0;
            const char* b = s.data();
            const char* e = s.data() + s.size();
            if (b != e && *b == '+') ++b;
            auto r = std::from_chars(b, e, v);
            if (s.empty() || r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
                throw InputError(path, where + "bad number '" + excerpt(s) + "' in column " + name);
            return v;
        };
        GroundTruthRow r;
        const double idx = num("index", 0.0);
        if (!(idx >= 0.0 && idx < 1e9 && idx == std::floor(idx)))
            throw InputError(path, where + "index must be a non-negative integer");
        r.index = int(idx);
        r.angle_deg = num("angle_deg", 0.0);
        r.time_s = num("time_s", 0.0);
        r.u_px = num("u_px", 0.0);
        r.v_px = num("v_px", 0.0);
        r.tumor_mm = glm::dvec3(num("x_mm", 0.0), num("y_mm", 0.0), num("z_mm", 0.0));
        r.displacement_mm = glm::dvec3(num("dx_mm", 0.0), num("dy_mm", 0.0), num("dz_mm", 0.0));
        rows.push_back(r);
    }
    if (rows.empty()) throw InputError(path, "no data rows");
    return rows;
}

void write_groundtruth_csv(const std::string& path, const std::vector<GroundTruthRow>& rows) {
    std::ostringstream out;
    out << "index,angle_deg,time_s,u_px,v_px,x_mm,y_mm,z_mm,dx_mm,dy_mm,dz_mm\n";
    char buf[512];
    for (const auto& r : rows) {
        for (double v : {r.angle_deg, r.time_s, r.u_px, r.v_px, r.tumor_mm.x, r.tumor_mm.y, r.tumor_mm.z,
                         r.displacement_mm.x, r.displacement_mm.y, r.displacement_mm.z})
            if (!std::isfinite(v))
                throw std::invalid_argument(path + ": non-finite value in row " + std::to_string(r.index));
        std::snprintf(buf, sizeof buf, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", r.index,
                      r.angle_deg, r.time_s, r.u_px, r.v_px, r.tumor_mm.x, r.tumor_mm.y, r.tumor_mm.z,
                      r.displacement_mm.x, r.displacement_mm.y, r.displacement_mm.z);
        out << buf;
    }
    write_text_atomically(path, out.str());
}

}  // namespace lt
