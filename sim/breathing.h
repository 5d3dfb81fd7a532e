// Tumour motion: a Lujan-type cos^2n breathing trace (cycle-to-cycle period and amplitude
// variation, baseline drift, AP/LR hysteresis), or a measured trace read from CSV.
// Displacements are in patient LPS mm from the planning (end-exhale) position.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace lt::sim {

struct BreathingParams {
    double amplitude_si_mm = 10.0;  // peak-to-peak, inhale moves the tumour inferiorly
    double amplitude_ap_mm = 4.0;   // inhale moves it anteriorly
    double amplitude_lr_mm = 2.0;   // inhale moves it laterally (to the patient's right here)
    double period_s = 4.0;
    int n = 2;                      // cos^2n: larger n, longer rest at exhale
    double period_variation = 0.1;  // relative sigma per cycle
    double amplitude_variation = 0.1;
    double drift_si_mm_per_min = 0.5;
    double hysteresis_cycles = 0.08;  // AP/LR phase lag behind SI (fraction of a cycle)
    std::uint64_t seed = 1;
};

// One sample of a trace: displacement (LPS, mm) at time_s.
struct TraceSample {
    double time_s = 0.0;
    glm::dvec3 displacement_mm{0.0};
};

class BreathingTrace {
public:
    // Lujan model over [0, duration_s] (cycles generated ahead, deterministic from the seed).
    static BreathingTrace lujan(const BreathingParams& p, double duration_s);
    // CSV `time_s,si_mm,ap_mm,lr_mm` (header optional; si + superior, ap + posterior,
    // lr + patient left). InputError naming the file and the line for bad rows.
    static BreathingTrace from_csv(const std::string& path);
    static BreathingTrace still();

    // Displacement at time t (linear interpolation for CSV traces, held at the ends).
    glm::dvec3 displacement_mm(double t_s) const;
    double end_time_s() const;
    bool is_csv() const { return !samples_.empty(); }

private:
    struct Cycle {
        double start_s, period_s, amplitude_scale;
    };
    BreathingParams params_;
    std::vector<Cycle> cycles_;           // Lujan
    std::vector<TraceSample> samples_;    // CSV
    bool still_ = false;
};

}  // namespace lt::sim
