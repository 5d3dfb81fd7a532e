// Robust timing for benchmarks on a shared, noisy machine: medians and quartiles, never means.
#pragma once
#include <chrono>
#include <functional>
#include <vector>

namespace lt::bench {

struct Timing {
    int runs = 0;
    double median_s = 0.0;
    double q1_s = 0.0, q3_s = 0.0;  // spread: inter-quartile range
    double min_s = 0.0, max_s = 0.0;
};

// Quartiles by linear interpolation between order statistics.
Timing summarize(std::vector<double> seconds);

// Runs fn `warmup` times untimed, then `runs` times timed.
Timing time_runs(int warmup, int runs, const std::function<void()>& fn);

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Indices of the points on the lower-left Pareto front of (time, error): no other point is
// at least as fast and at least as accurate with one of them strictly better.
std::vector<std::size_t> pareto_front(const std::vector<double>& time_s, const std::vector<double>& error);

}  // namespace lt::bench
