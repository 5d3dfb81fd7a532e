// Breathing traces: the Lujan model's shape and the CSV reader's validation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "sim/breathing.h"
#include "support/test_support.h"

using namespace lt;
using namespace lt::sim;

namespace {

std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
    const std::string path = dir + "/" + name;
    std::ofstream(path) << text;
    return path;
}

}  // namespace

TEST(SimBreathing, LujanWithoutVariationIsTheTextbookCurve) {
    BreathingParams p;
    p.amplitude_si_mm = 12.0;
    p.amplitude_ap_mm = 3.0;
    p.amplitude_lr_mm = 0.0;
    p.period_s = 4.0;
    p.n = 2;
    p.period_variation = 0.0;
    p.amplitude_variation = 0.0;
    p.drift_si_mm_per_min = 0.0;
    p.hysteresis_cycles = 0.0;
    const BreathingTrace t = BreathingTrace::lujan(p, 60.0);
    // The curve is symmetric about peak inhale: bisect the two half-amplitude crossings of
    // one cycle; their midpoint is the peak, and end-exhale lies half a period before it.
    auto si = [&](double s) { return t.displacement_mm(s).z; };
    double t_min = 0.0;
    for (double s = 0.0; s < 4.0; s += 1e-3)
        if (si(s) < si(t_min)) t_min = s;
    auto crossing = [&](double a, double b) {  // si(a) and si(b) on opposite sides of -6
        for (int it = 0; it < 100; ++it) {
            const double m = 0.5 * (a + b);
            ((si(a) + 6.0) * (si(m) + 6.0) <= 0.0 ? b : a) = m;
        }
        return 0.5 * (a + b);
    };
    const double peak = 0.5 * (crossing(t_min - 1.0, t_min) + crossing(t_min, t_min + 1.0));
    const double t_exhale = peak - 2.0;
    for (double f : {0.1, 0.25, 0.5, 0.8}) {
        const double expect = -12.0 * std::pow(std::sin(M_PI * f), 4);
        const glm::dvec3 d = t.displacement_mm(t_exhale + 4.0 * (3.0 + f));
        if (!(std::abs(d.z - expect) < 1e-6)) ADD_FAILURE() << f << ": " << d.z << " vs " << expect;
        if (!(std::abs(d.y - expect / 4.0) < 1e-6)) ADD_FAILURE() << "ap " << d.y;
        EXPECT_EQ(d.x, 0.0);
    }
}

TEST(SimBreathing, VariationDriftAndHysteresis) {
    BreathingParams p;  // defaults: 10 mm SI, variation, drift 0.5 mm/min, AP lag
    p.seed = 4;
    const BreathingTrace t = BreathingTrace::lujan(p, 120.0);
    double min_si = 0, max_si = -100, late_raw_max = -100;
    std::vector<double> peaks;
    double prev = 0.0, prev2 = 0.0;
    for (double s = 0.0; s <= 120.0; s += 0.01) {
        const double si = t.displacement_mm(s).z - p.drift_si_mm_per_min * s / 60.0;
        min_si = std::min(min_si, si);
        max_si = std::max(max_si, si);
        if (prev < prev2 && prev < si && prev < -5.0) peaks.push_back(-prev);  // local inhale maxima
        prev2 = prev;
        prev = si;
        if (s >= 100.0) late_raw_max = std::max(late_raw_max, t.displacement_mm(s).z);
    }
    EXPECT_LE(max_si, 1e-9);  // never above the end-exhale position (drift removed)
    EXPECT_GT(-min_si, 10.0);  // some cycles deeper than nominal...
    ASSERT_GT(peaks.size(), 20u);
    const auto [lo, hi] = std::minmax_element(peaks.begin(), peaks.end());
    EXPECT_GT(*hi - *lo, 1.0);  // ...and cycle-to-cycle amplitude varies
    // Drift: the end-exhale baseline has moved by drift × time late in the scan.
    EXPECT_GT(late_raw_max, 0.95 * p.drift_si_mm_per_min * 100.0 / 60.0);
    EXPECT_LE(late_raw_max, p.drift_si_mm_per_min * 120.0 / 60.0 + 1e-9);
    // Hysteresis: AP lags SI, so the AP value at the SI peak is not its own peak.
    BreathingParams q = p;
    q.period_variation = q.amplitude_variation = 0.0;
    q.drift_si_mm_per_min = 0.0;
    const BreathingTrace h = BreathingTrace::lujan(q, 30.0);
    double t_si_peak = 0, si_best = 0, t_ap_peak = 0, ap_best = 0;
    for (double s = 10.0; s < 10.0 + q.period_s; s += 1e-3) {
        const glm::dvec3 d = h.displacement_mm(s);
        if (d.z < si_best) si_best = d.z, t_si_peak = s;
        if (d.y < ap_best) ap_best = d.y, t_ap_peak = s;
    }
    EXPECT_NEAR(t_ap_peak - t_si_peak, q.hysteresis_cycles * q.period_s, 0.01);
}

TEST(SimBreathing, CsvTraceInterpolatesLinearly) {
    const std::string dir = lt::test::scratch_dir("sim_breathing_csv");
    const std::string path =
        write_file(dir, "t.csv", "time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n1.0,-10,2,1\r\n\n3.0,-10,4,-1\n");
    const BreathingTrace t = BreathingTrace::from_csv(path);
    const glm::dvec3 d = t.displacement_mm(0.5);
    EXPECT_NEAR(d.z, -5.0, 1e-12);  // si -> z
    EXPECT_NEAR(d.y, 1.0, 1e-12);   // ap -> y
    EXPECT_NEAR(d.x, 0.5, 1e-12);   // lr -> x
    EXPECT_NEAR(t.displacement_mm(2.0).y, 3.0, 1e-12);
    EXPECT_NEAR(t.displacement_mm(10.0).x, -1.0, 1e-12);  // held after the end
    EXPECT_DOUBLE_EQ(t.end_time_s(), 3.0);
    // No header is fine too.
    EXPECT_NO_THROW(BreathingTrace::from_csv(write_file(dir, "nohdr.csv", "0,0,0,0\n1,1,1,1\n")));
}

TEST(SimBreathing, BadCsvTracesNameFileAndLine) {
    const std::string dir = lt::test::scratch_dir("sim_breathing_bad");
    const std::vector<std::pair<std::string, std::string>> cases{
        {"time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n1,abc,0,0\n", "line 3"},
        {"time_s,si_mm,ap_mm,lr_mm\n0,0,0\n1,0,0,0\n", "line 2"},
        {"time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n0,1,0,0\n", "increase"},
        {"time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n1,nan,0,0\n", "line 3"},
        {"time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n1,0,0,0,5\n", "line 3"},
        {"time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n1,500,0,0\n", "200 mm"},
        {"time_s,si_mm,ap_mm,lr_mm\n0,0,0,0\n", "at least 2"},
        {"", "at least 2"},
        {"time_s,lr_mm,ap_mm,si_mm\n0,0,0,0\n1,0,0,0\n", "header"},
        {"time_s,si_mm,ap_mm,lr_mm\n-1,0,0,0\n1,0,0,0\n", "negative"},
    };
    int i = 0;
    for (const auto& [text, expect] : cases) {
        const std::string path = write_file(dir, "bad" + std::to_string(i++) + ".csv", text);
        try {
            BreathingTrace::from_csv(path);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;
            EXPECT_NE(msg.find(expect), std::string::npos) << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        }
    }
    EXPECT_THROW(BreathingTrace::from_csv(dir + "/missing.csv"), InputError);
}
