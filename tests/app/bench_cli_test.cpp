// `lungtrack bench --quick`: the whole bench on the small preset, as CI runs it. Checks that
// every output exists and is sane (sections, finite timings, accuracies in range, peers
// present when installed, plots drawn); no timing assertions.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;
using Row = std::map<std::string, std::string>;

std::vector<std::string> split_csv_line(const std::string& line) {
    std::vector<std::string> out(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
            else if (c == '"') quoted = false;
            else out.back() += c;
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            out.emplace_back();
        } else {
            out.back() += c;
        }
    }
    return out;
}

std::vector<Row> read_csv(const std::string& path) {
    std::ifstream f(path);
    std::string line;
    std::vector<Row> rows;
    if (!std::getline(f, line)) return rows;
    const auto header = split_csv_line(line);
    while (std::getline(f, line)) {
        const auto v = split_csv_line(line);
        EXPECT_EQ(v.size(), header.size()) << line;
        Row r;
        for (std::size_t i = 0; i < header.size() && i < v.size(); ++i) r[header[i]] = v[i];
        rows.push_back(r);
    }
    return rows;
}

double num(const Row& r, const std::string& k) {
    const auto it = r.find(k);
    if (it == r.end() || it->second.empty()) return NAN;
    return std::atof(it->second.c_str());
}

const Row* find(const std::vector<Row>& rows, const std::string& section, const std::string& engine,
                const std::string& variant_prefix) {
    for (const Row& r : rows)
        if (r.at("section") == section && r.at("engine") == engine && r.at("variant").rfind(variant_prefix, 0) == 0) return &r;
    return nullptr;
}

std::string slurp(const std::string& path) {
    std::ifstream f(path);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

TEST(BenchCli, QuickRunWritesSaneTablesAndPlots) {
    const std::string dir = lt::test::scratch_dir("bench_quick");
    const auto run = lt::test::run_lungtrack("bench --quick --repeats 1 --out " + dir);
    ASSERT_EQ(run.exit_status, 0) << run.output;

    const auto rows = read_csv(dir + "/bench.csv");
    ASSERT_GE(rows.size(), 20u);
    std::set<std::string> sections;
    for (const Row& r : rows) {
        sections.insert(r.at("section"));
        const double med = num(r, "median_s"), q1 = num(r, "q1_s"), q3 = num(r, "q3_s");
        if (!(med > 0.0 && std::isfinite(med))) ADD_FAILURE() << r.at("variant") << ": median " << med;
        if (!(q1 <= med && med <= q3)) ADD_FAILURE() << r.at("variant") << ": quartiles " << q1 << " " << med << " " << q3;
        const double w = num(r, "within_2mm");
        if (!std::isnan(w) && !(w >= 0.0 && w <= 1.0)) ADD_FAILURE() << r.at("variant") << ": within_2mm " << w;
    }
    for (const char* s : {"drr", "search", "series", "sweep-drr", "sweep-track"}) EXPECT_TRUE(sections.count(s)) << s;

    // The DRR reference has zero error against itself; every other DRR a finite, small one.
    const Row* exact = find(rows, "drr", "cpu", "exact");
    ASSERT_NE(exact, nullptr);
    EXPECT_EQ(num(*exact, "err_max"), 0.0);
    for (const Row& r : rows)
        if (r.at("section") == "drr" || r.at("section") == "sweep-drr") {
            const double e = num(r, "rel_rms_pct");
            if (!(e >= 0.0 && e < 10.0)) ADD_FAILURE() << r.at("engine") << " " << r.at("variant") << ": RMS " << e << " %";
        }
    // Binning costs accuracy: 4 is worse than 2 (a coarser detector loses detail).
    const Row* b2 = find(rows, "sweep-drr", "cpu", "exact, binning 2");
    const Row* b4 = find(rows, "sweep-drr", "cpu", "exact, binning 4");
    ASSERT_TRUE(b2 && b4);
    EXPECT_LT(num(*b2, "rel_rms_pct"), num(*b4, "rel_rms_pct"));

    // GL rows (llvmpipe here): the exact pass agrees with the CPU exact DRR to float rounding.
    const Row* gl_exact = find(rows, "drr", "gl-llvmpipe", "exact");
    ASSERT_NE(gl_exact, nullptr) << "no GL rows; GL must work in CI (llvmpipe)";
    if (!(num(*gl_exact, "rel_rms_pct") < 1e-2)) ADD_FAILURE() << "GL exact RMS " << num(*gl_exact, "rel_rms_pct");

    // Searches: ours agrees with its own double reference, OpenCV to float precision, same peak.
    for (const Row& r : rows)
        if (r.at("section") == "search") {
            const double e = num(r, "err_max"), p = num(r, "peak_offset_px");
            const double tol = r.at("engine") == "cpu" ? 1e-9 : 1e-4;
            if (!(e < tol)) ADD_FAILURE() << r.at("engine") << " " << r.at("variant") << ": max dCC " << e;
            if (!(p == 0.0)) ADD_FAILURE() << r.at("engine") << " " << r.at("variant") << ": peak moved " << p << " px";
        }
    ASSERT_NE(find(rows, "search", "opencv", "whole image"), nullptr);
    const Row* ours_full = find(rows, "search", "cpu", "whole image, auto");
    ASSERT_NE(ours_full, nullptr);
    EXPECT_TRUE(std::isfinite(num(*ours_full, "ratio_to_peer")));

    // The series is scored against the ground truth.
    const Row* series = find(rows, "series", "cpu", "two-stage tracker");
    ASSERT_NE(series, nullptr);
    if (!(num(*series, "within_2mm") >= 0.5)) ADD_FAILURE() << "within 2 mm " << num(*series, "within_2mm");
    if (!(num(*series, "median_err_mm") < 2.0)) ADD_FAILURE() << "median error " << num(*series, "median_err_mm");

    // Peers: plastimatch rows when it is installed, a note saying so when it is not.
    const std::string md = slurp(dir + "/bench.md");
    if (std::system("command -v plastimatch >/dev/null 2>&1") == 0) {
        const Row* pl = find(rows, "drr", "plastimatch", "exact");
        ASSERT_NE(pl, nullptr);
        // Same CT, geometry and conventions: its Siddon DRR is close to ours.
        if (!(num(*pl, "rel_rms_pct") < 2.0)) ADD_FAILURE() << "plastimatch exact vs ours: " << num(*pl, "rel_rms_pct") << " %";
        EXPECT_TRUE(std::isfinite(num(*exact, "ratio_to_peer")));
    } else {
        EXPECT_NE(md.find("not installed"), std::string::npos);
    }

    for (const char* h : {"## DRR", "## Cross search", "## Whole series", "## Recommended defaults", "bench_drr.png"})
        EXPECT_NE(md.find(h), std::string::npos) << h;
    for (const char* png : {"bench_drr.png", "bench_search.png", "bench_track.png"}) {
        const std::string path = dir + "/" + png;
        auto in = OIIO::ImageInput::open(path);
        ASSERT_TRUE(in) << path;
        const int w = in->spec().width, h = in->spec().height, ch = in->spec().nchannels;
        ASSERT_GE(ch, 3);
        std::vector<unsigned char> px(std::size_t(w) * h * ch);
        ASSERT_TRUE(in->read_image(0, 0, 0, ch, OIIO::TypeDesc::UINT8, px.data()));
        // Something drawn, and the Pareto front's red ring present.
        long ink = 0, red = 0;
        for (std::size_t k = 0; k + 2 < px.size(); k += ch) {
            ink += px[k] < 128 && px[k + 1] < 128 && px[k + 2] < 128;
            red += px[k] == 200 && px[k + 1] == 30 && px[k + 2] == 30;
        }
        EXPECT_GT(ink, 2000) << png;
        EXPECT_GT(red, 40) << png;
    }
}

TEST(BenchCli, BadOptionsExit2) {
    const std::string dir = lt::test::scratch_dir("bench_bad");
    EXPECT_EQ(lt::test::run_lungtrack("bench --quick --repeats 0 --out " + dir).exit_status, 2);
    EXPECT_EQ(lt::test::run_lungtrack("bench --quick --bogus --out " + dir).exit_status, 2);
    EXPECT_EQ(lt::test::run_lungtrack("bench --quick --preset huge --out " + dir).exit_status, 2);
    EXPECT_FALSE(fs::exists(dir + "/bench.csv"));
}

}  // namespace
