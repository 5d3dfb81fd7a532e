#include "tracking/motion3d_cli_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace lt::test {

void check_motion3d_outputs(const std::string& out) {
    std::ifstream sf(out + "/summary.json");
    std::stringstream ss;
    ss << sf.rdbuf();
    const nlohmann::json s = nlohmann::json::parse(ss.str());
    ASSERT_TRUE(s.contains("motion3d")) << "no motion3d block";
    const auto& m = s["motion3d"];
    for (const char* k : {"method", "frames_used", "time_ordered", "mean_mm", "planned_centroid_mm", "offset_mm", "sd_mm",
                          "range_5_95_mm", "correlation", "mean_uncertainty_mm"})
        EXPECT_TRUE(m.contains(k)) << "motion3d has no " << k;
    EXPECT_EQ(m["method"], "poulsen");
    EXPECT_EQ(m["status"], "ok");
    EXPECT_TRUE(m["time_ordered"].get<bool>());
    int trusted = 0;
    for (const auto& [k, v] : s["status_counts"].items())
        if (k == "ok" || k == "recovered") trusted += v.get<int>();
    EXPECT_EQ(m["frames_used"].get<int>() + int(m["rejected_frames"].size()), trusted);
    for (int a = 0; a < 3; ++a) {
        const double off = m["offset_mm"][a].get<double>();
        EXPECT_TRUE(std::abs(m["mean_mm"][a].get<double>() - m["planned_centroid_mm"][a].get<double>() - off) < 1e-9);
        const double sd = m["sd_mm"][a].get<double>(), lo = m["range_5_95_mm"][a][0].get<double>(),
                     hi = m["range_5_95_mm"][a][1].get<double>();
        EXPECT_TRUE(sd > 0.0 && sd < 20.0) << sd;
        EXPECT_TRUE(lo < hi) << lo << " " << hi;
        EXPECT_TRUE(std::abs(m["correlation"][a][a].get<double>() - 1.0) < 1e-12);
        EXPECT_TRUE(m["mean_uncertainty_mm"][a].get<double>() > 0.0);
    }
    // Against the synth truth (issue #13's targets): RMS <= 1 mm per axis, mean within 0.5 mm,
    // SD within 0.5 mm; and better than the naive baseline on the depth-blind axes (LR, AP).
    ASSERT_TRUE(s.contains("motion3d_groundtruth"));
    const auto& g = s["motion3d_groundtruth"];
    for (int a = 0; a < 3; ++a) {
        const double rms = g["poulsen"]["rms_mm"][a].get<double>();
        EXPECT_TRUE(rms <= 1.0) << "axis " << a << " rms " << rms;
        EXPECT_TRUE(std::abs(g["poulsen"]["mean_error_mm"][a].get<double>()) <= 0.5) << "axis " << a;
        EXPECT_TRUE(std::abs(g["poulsen"]["sd_error_mm"][a].get<double>()) <= 0.5) << "axis " << a;
    }
    for (int a = 0; a < 2; ++a)
        EXPECT_LT(g["poulsen"]["rms_mm"][a].get<double>(), g["iso-plane"]["rms_mm"][a].get<double>()) << "axis " << a;

    // trajectory3d.csv: the contract's columns, one row per trusted frame, finite numbers, time order.
    std::ifstream cf(out + "/trajectory3d.csv");
    std::string line;
    ASSERT_TRUE(std::getline(cf, line));
    EXPECT_EQ(line, "index,time_s,x_mm,y_mm,z_mm,sd_lr_mm,sd_ap_mm,sd_si_mm");
    int rows = 0;
    double last_t = -1.0;
    while (std::getline(cf, line)) {
        std::istringstream ls(line);
        std::string f;
        std::vector<double> v;
        while (std::getline(ls, f, ',')) v.push_back(std::stod(f));
        ASSERT_EQ(v.size(), 8u) << line;
        for (double x : v) EXPECT_TRUE(std::isfinite(x)) << line;
        EXPECT_GE(v[1], last_t);
        last_t = v[1];
        ++rows;
    }
    EXPECT_EQ(rows, m["frames_used"].get<int>());
}

}  // namespace lt::test
