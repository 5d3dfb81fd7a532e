#include "sim/breathing.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/errors.h"
#include "io/csv.h"
#include "sim/rng.h"

namespace lt::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// cos^2n(πψ − π/2) = sin^2n(πψ): 0 at end-exhale (ψ = 0), 1 at peak inhale (ψ = ½).
double lujan_shape(double psi, int n) {
    const double s = std::sin(kPi * psi);
    return std::pow(s * s, n);
}

bool parse_double(const std::string& s, double& v) {
    const char* b = s.c_str();
    while (*b == ' ' || *b == '\t') ++b;
    char* e = nullptr;
    v = std::strtod(b, &e);
    if (e == b) return false;
    while (*e == ' ' || *e == '\t' || *e == '\r') ++e;
    return *e == '\0' && std::isfinite(v);
}

}  // namespace

BreathingTrace BreathingTrace::still() {
    BreathingTrace t;
    t.still_ = true;
    return t;
}

BreathingTrace BreathingTrace::lujan(const BreathingParams& p, double duration_s) {
    BreathingTrace t;
    t.params_ = p;
    Rng rng(hash_combine(p.seed, 0xB7u));
    // Start somewhere in a cycle so the first projection is not always at exhale.
    double start = -rng.uniform() * p.period_s;
    while (start <= duration_s + p.period_s) {
        const double period = p.period_s * std::clamp(1.0 + p.period_variation * rng.gaussian(), 0.5, 1.5);
        const double amp = std::clamp(1.0 + p.amplitude_variation * rng.gaussian(), 0.5, 1.5);
        t.cycles_.push_back({start, period, amp});
        start += period;
    }
    return t;
}

BreathingTrace BreathingTrace::from_csv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot open the breathing trace");
    BreathingTrace t;
    std::string line;
    int line_no = 0;
    constexpr std::size_t kMaxRows = 10'000'000;
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.find_first_not_of(" \t") == std::string::npos) continue;
        if (line_no == 1 && line.find("time_s") != std::string::npos) {
            std::string h;
            for (char c : line)
                if (c != ' ' && c != '\t') h += c;
            if (h != "time_s,si_mm,ap_mm,lr_mm")
                throw InputError(path, "line 1: header must be 'time_s,si_mm,ap_mm,lr_mm'");
            continue;
        }
        const std::vector<std::string> f = split_csv_line(line);
        const std::string where = "line " + std::to_string(line_no) + ": ";
        if (f.size() != 4) throw InputError(path, where + "expected 4 comma-separated values, got " + std::to_string(f.size()));
        double v[4];
        for (int i = 0; i < 4; ++i)
            if (!parse_double(f[i], v[i])) throw InputError(path, where + "'" + f[i] + "' is not a finite number");
        if (v[0] < 0.0) throw InputError(path, where + "time_s must not be negative");
        if (!t.samples_.empty() && !(v[0] > t.samples_.back().time_s))
            throw InputError(path, where + "time_s must increase strictly");
        for (int i = 1; i < 4; ++i)
            if (std::abs(v[i]) > 200.0) throw InputError(path, where + "displacement beyond 200 mm");
        if (t.samples_.size() >= kMaxRows) throw InputError(path, "more than 10 million rows");
        // si + superior (= +z), ap + posterior (= +y), lr + left (= +x): LPS components.
        t.samples_.push_back({v[0], glm::dvec3(v[3], v[2], v[1])});
    }
    if (in.bad()) throw InputError(path, "read error");
    if (t.samples_.size() < 2) throw InputError(path, "a trace needs at least 2 rows");
    return t;
}

double BreathingTrace::end_time_s() const {
    if (!samples_.empty()) return samples_.back().time_s;
    return 1e300;
}

glm::dvec3 BreathingTrace::displacement_mm(double t) const {
    if (still_) return glm::dvec3(0.0);
    if (!samples_.empty()) {
        if (t <= samples_.front().time_s) return samples_.front().displacement_mm;
        if (t >= samples_.back().time_s) return samples_.back().displacement_mm;
        auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                                   [](double x, const TraceSample& s) { return x < s.time_s; });
        const TraceSample& b = *it;
        const TraceSample& a = *(it - 1);
        const double w = (t - a.time_s) / (b.time_s - a.time_s);
        return a.displacement_mm + w * (b.displacement_mm - a.displacement_mm);
    }
    if (cycles_.empty()) return glm::dvec3(0.0);
    auto it = std::upper_bound(cycles_.begin(), cycles_.end(), t, [](double x, const Cycle& c) { return x < c.start_s; });
    const Cycle& c = it == cycles_.begin() ? cycles_.front() : *(it - 1);
    const double psi = (t - c.start_s) / c.period_s;
    // AP/LR lag SI: the path is a loop (hysteresis), not a line.
    const double lag = params_.hysteresis_cycles;
    const double si = lujan_shape(psi, params_.n), other = lujan_shape(psi - lag, params_.n);
    const double drift = params_.drift_si_mm_per_min * t / 60.0;
    return glm::dvec3(-params_.amplitude_lr_mm * c.amplitude_scale * other,
                      -params_.amplitude_ap_mm * c.amplitude_scale * other,
                      -params_.amplitude_si_mm * c.amplitude_scale * si + drift);
}

}  // namespace lt::sim
