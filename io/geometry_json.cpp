// geometry.json, strictly: every object's keys are checked against the schema of DESIGN.md.
#include "io/geometry_json.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"

namespace lt {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kMaxDetectorPixels = 16384;       // per side
constexpr std::size_t kMaxProjections = 1 << 20;
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t(256) << 20;

struct Ctx {
    const std::string& file;
    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw InputError(file, where.empty() ? what : where + ": " + what);
    }
};

void check_keys(const Ctx& c, const json& obj, const std::string& where, const std::set<std::string>& allowed) {
    if (!obj.is_object()) c.fail(where, "expected an object");
    for (auto it = obj.begin(); it != obj.end(); ++it)
        if (!allowed.count(it.key())) c.fail(where, "unknown key \"" + excerpt(it.key()) + "\"");
}

const json& need(const Ctx& c, const json& obj, const std::string& where, const std::string& key) {
    auto it = obj.find(key);
    if (it == obj.end()) c.fail(where, "missing field \"" + key + "\"");
    return *it;
}

std::string path_of(const std::string& where, const std::string& key) { return where.empty() ? key : where + "." + key; }

double number(const Ctx& c, const json& v, const std::string& where) {
    if (!v.is_number()) c.fail(where, "expected a number");
    double d = v.get<double>();
    if (!std::isfinite(d)) c.fail(where, "number is not finite");
    return d;
}

double positive(const Ctx& c, const json& v, const std::string& where) {
    double d = number(c, v, where);
    if (!(d > 0.0)) c.fail(where, "must be positive");
    return d;
}

long long integer(const Ctx& c, const json& v, const std::string& where) {
    if (!v.is_number_integer()) c.fail(where, "expected an integer");
    if (v.is_number_unsigned()) {
        auto u = v.get<std::uint64_t>();
        if (u > std::uint64_t(std::numeric_limits<long long>::max())) c.fail(where, "integer too large");
        return (long long)u;
    }
    return v.get<long long>();
}

std::vector<double> numbers(const Ctx& c, const json& v, const std::string& where, std::size_t n) {
    if (!v.is_array() || v.size() != n) c.fail(where, "expected an array of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < n; ++i) out.push_back(number(c, v[i], where + "[" + std::to_string(i) + "]"));
    return out;
}

// First pass over the text: JSON syntax, numbers within double range, no duplicate keys
// (nlohmann would silently keep the last one).
struct SyntaxCheck : nlohmann::json_sax<json> {
    std::vector<std::set<std::string>> keys;
    std::string duplicate, error;
    std::size_t error_pos = 0;
    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override {
        keys.emplace_back();
        return true;
    }
    bool key(string_t& k) override {
        if (!keys.back().insert(k).second) {
            duplicate = k;
            return false;
        }
        return true;
    }
    bool end_object() override {
        keys.pop_back();
        return true;
    }
    bool start_array(std::size_t) override { return true; }
    bool end_array() override { return true; }
    bool parse_error(std::size_t pos, const std::string&, const nlohmann::detail::exception& ex) override {
        error_pos = pos;
        error = ex.what();
        // "[json.exception.out_of_range.406] number overflow parsing '1e999'": a non-finite number.
        if (ex.id == 406) error = "non-finite number (out of double range): " + error;
        return false;
    }
};

}  // namespace

CbctGeometry read_geometry_json(const std::string& path) {
    const Ctx c{path};
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) c.fail("", "cannot open file (missing or not a regular file)");
    auto size = fs::file_size(path, ec);
    if (ec) c.fail("", "cannot read file size");
    if (size > kMaxFileBytes) c.fail("", "file is absurdly large for a geometry description");
    std::ifstream in(path, std::ios::binary);
    if (!in) c.fail("", "cannot open file");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    SyntaxCheck check;
    if (!json::sax_parse(text, &check)) {
        if (!check.duplicate.empty()) c.fail("", "duplicate key \"" + excerpt(check.duplicate) + "\"");
        const std::size_t at = std::min(check.error_pos, text.size());
        const auto line = 1 + std::count(text.begin(), text.begin() + std::ptrdiff_t(at), '\n');
        c.fail("", "not valid JSON at line " + std::to_string(line) + ": " + check.error);
    }
    const json j = json::parse(text);
    check_keys(c, j, "", {"format", "version", "sad_mm", "sid_mm", "detector", "isocenter_mm", "values", "i0",
                          "projections"});
    const json& fmt = need(c, j, "", "format");
    if (!fmt.is_string() || fmt.get<std::string>() != "lungtrack-geometry")
        c.fail("format", "must be \"lungtrack-geometry\"");
    if (integer(c, need(c, j, "", "version"), "version") != 1) c.fail("version", "only version 1 is supported");

    CbctGeometry g;
    g.sad_mm = positive(c, need(c, j, "", "sad_mm"), "sad_mm");
    g.sid_mm = positive(c, need(c, j, "", "sid_mm"), "sid_mm");
    if (!(g.sid_mm > g.sad_mm)) c.fail("sid_mm", "must be larger than sad_mm (the detector lies beyond the isocentre)");

    const json& det = need(c, j, "", "detector");
    check_keys(c, det, "detector", {"cols", "rows", "pixel_mm"});
    long long cols = integer(c, need(c, det, "detector", "cols"), "detector.cols");
    long long rows = integer(c, need(c, det, "detector", "rows"), "detector.rows");
    if (cols <= 0 || cols > kMaxDetectorPixels) c.fail("detector.cols", "must be in 1.." + std::to_string(kMaxDetectorPixels));
    if (rows <= 0 || rows > kMaxDetectorPixels) c.fail("detector.rows", "must be in 1.." + std::to_string(kMaxDetectorPixels));
    g.detector.cols = int(cols);
    g.detector.rows = int(rows);
    auto px = numbers(c, need(c, det, "detector", "pixel_mm"), "detector.pixel_mm", 2);
    if (!(px[0] > 0.0 && px[1] > 0.0)) c.fail("detector.pixel_mm", "pixel sizes must be positive");
    g.detector.pixel_u_mm = px[0];
    g.detector.pixel_v_mm = px[1];

    auto iso = numbers(c, need(c, j, "", "isocenter_mm"), "isocenter_mm", 3);
    g.isocenter_mm = glm::dvec3(iso[0], iso[1], iso[2]);

    const json& values = need(c, j, "", "values");
    if (!values.is_string()) c.fail("values", "expected \"line_integral\" or \"intensity\"");
    const std::string vs = values.get<std::string>();
    if (vs == "line_integral") {
        g.values = ProjectionValues::LineIntegral;
        if (j.contains("i0")) c.fail("i0", "only meaningful with \"values\": \"intensity\"");
    } else if (vs == "intensity") {
        g.values = ProjectionValues::Intensity;
        if (!j.contains("i0")) c.fail("", "\"values\": \"intensity\" needs a positive \"i0\"");
        g.i0 = positive(c, j["i0"], "i0");
    } else {
        c.fail("values", "expected \"line_integral\" or \"intensity\", got \"" + excerpt(vs) + "\"");
    }

    const json& projs = need(c, j, "", "projections");
    if (!projs.is_array()) c.fail("projections", "expected an array");
    if (projs.empty()) c.fail("projections", "no projections (zero entries)");
    if (projs.size() > kMaxProjections) c.fail("projections", "absurd number of projections");
    g.projections.reserve(projs.size());
    for (std::size_t i = 0; i < projs.size(); ++i) {
        const std::string w = "projections[" + std::to_string(i) + "]";
        const json& p = projs[i];
        check_keys(c, p, w, {"file", "index_in_file", "angle_deg", "time_s", "offset_mm"});
        ProjectionEntry e;
        const json& f = need(c, p, w, "file");
        if (!f.is_string() || f.get<std::string>().empty()) c.fail(path_of(w, "file"), "expected a non-empty string");
        e.file = f.get<std::string>();
        if (p.contains("index_in_file")) {
            long long k = integer(c, p["index_in_file"], path_of(w, "index_in_file"));
            if (k < 0 || k > (1 << 20)) c.fail(path_of(w, "index_in_file"), "must be an integer >= 0");
            e.index_in_file = int(k);
        }
        e.angle_deg = number(c, need(c, p, w, "angle_deg"), path_of(w, "angle_deg"));
        if (p.contains("time_s")) e.time_s = number(c, p["time_s"], path_of(w, "time_s"));
        if (p.contains("offset_mm")) {
            auto o = numbers(c, p["offset_mm"], path_of(w, "offset_mm"), 2);
            e.offset_mm = glm::dvec2(o[0], o[1]);
        }
        g.projections.push_back(std::move(e));
    }
    g.base_dir = fs::path(path).parent_path().string();
    if (g.base_dir.empty()) g.base_dir = ".";
    return g;
}

void write_geometry_json(const std::string& path, const CbctGeometry& g) {
    // Refuse to write what read_geometry_json would refuse to read.
    auto finite = [&](double v, const char* what) {
        if (!std::isfinite(v)) throw std::invalid_argument(path + ": non-finite " + what);
    };
    finite(g.sad_mm, "sad_mm");
    finite(g.sid_mm, "sid_mm");
    finite(g.detector.pixel_u_mm, "pixel_mm");
    finite(g.detector.pixel_v_mm, "pixel_mm");
    finite(g.i0, "i0");
    for (int a = 0; a < 3; ++a) finite(g.isocenter_mm[a], "isocenter_mm");
    for (const auto& e : g.projections) {
        // geometry.json holds image files only: vendor frames are converted first (lungtrack convert).
        if (e.format != ProjectionFormat::Image || e.flip_rows)
            throw std::invalid_argument(path + ": " + e.file + " is a vendor or RTK frame: convert it to line integrals first");
        finite(e.angle_deg, "angle_deg");
        finite(e.time_s, "time_s");
        finite(e.offset_mm.x, "offset_mm");
        finite(e.offset_mm.y, "offset_mm");
    }
    using ojson = nlohmann::ordered_json;  // keeps the schema's key order in the file
    ojson j;
    j["format"] = "lungtrack-geometry";
    j["version"] = 1;
    j["sad_mm"] = g.sad_mm;
    j["sid_mm"] = g.sid_mm;
    j["detector"] = {{"cols", g.detector.cols},
                     {"rows", g.detector.rows},
                     {"pixel_mm", {g.detector.pixel_u_mm, g.detector.pixel_v_mm}}};
    j["isocenter_mm"] = {g.isocenter_mm.x, g.isocenter_mm.y, g.isocenter_mm.z};
    j["values"] = g.values == ProjectionValues::Intensity ? "intensity" : "line_integral";
    if (g.values == ProjectionValues::Intensity) j["i0"] = g.i0;
    ojson projs = ojson::array();
    for (const auto& e : g.projections) {
        ojson p;
        p["file"] = e.file;
        if (e.index_in_file >= 0) p["index_in_file"] = e.index_in_file;
        p["angle_deg"] = e.angle_deg;
        p["time_s"] = e.time_s;
        if (e.offset_mm != glm::dvec2(0.0)) p["offset_mm"] = {e.offset_mm.x, e.offset_mm.y};
        projs.push_back(std::move(p));
    }
    j["projections"] = std::move(projs);
    write_text_atomically(path, j.dump(1) + "\n");
}

}  // namespace lt
