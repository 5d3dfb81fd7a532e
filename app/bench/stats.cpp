#include "app/bench/stats.h"

#include <algorithm>
#include <cmath>

namespace lt::bench {

static double quantile(const std::vector<double>& sorted, double q) {
    if (sorted.empty()) return 0.0;
    const double pos = q * double(sorted.size() - 1);
    const std::size_t lo = std::size_t(std::floor(pos));
    const std::size_t hi = std::min(sorted.size() - 1, lo + 1);
    const double f = pos - double(lo);
    return sorted[lo] * (1.0 - f) + sorted[hi] * f;
}

Timing summarize(std::vector<double> s) {
    Timing t;
    t.runs = int(s.size());
    if (s.empty()) return t;
    std::sort(s.begin(), s.end());
    t.median_s = quantile(s, 0.5);
    t.q1_s = quantile(s, 0.25);
    t.q3_s = quantile(s, 0.75);
    t.min_s = s.front();
    t.max_s = s.back();
    return t;
}

Timing time_runs(int warmup, int runs, const std::function<void()>& fn) {
    for (int i = 0; i < warmup; ++i) fn();
    std::vector<double> s;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        fn();
        s.push_back(seconds_since(t0));
    }
    return summarize(std::move(s));
}

std::vector<std::size_t> pareto_front(const std::vector<double>& time_s, const std::vector<double>& error) {
    std::vector<std::size_t> front;
    const std::size_t n = std::min(time_s.size(), error.size());
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(time_s[i]) || !std::isfinite(error[i])) continue;
        bool dominated = false;
        for (std::size_t j = 0; j < n && !dominated; ++j) {
            if (j == i || !std::isfinite(time_s[j]) || !std::isfinite(error[j])) continue;
            const bool no_worse = time_s[j] <= time_s[i] && error[j] <= error[i];
            const bool better = time_s[j] < time_s[i] || error[j] < error[i];
            dominated = no_worse && better;
        }
        if (!dominated) front.push_back(i);
    }
    return front;
}

}  // namespace lt::bench
