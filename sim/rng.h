// Deterministic random numbers of our own (not std distributions, whose output differs
// between library versions): splitmix64 hashing, xoshiro256** streams, Gaussian and
// Poisson samplers, and smooth value noise for anatomical texture.
#pragma once
#include <cmath>
#include <cstdint>

namespace lt::sim {

inline std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

// Hash of several integers: order matters, all bits mix.
inline std::uint64_t hash_combine(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0) {
    std::uint64_t h = splitmix64(seed ^ 0x5851F42D4C957F2Dull);
    h = splitmix64(h ^ a);
    h = splitmix64(h ^ b);
    return splitmix64(h ^ c);
}

// Uniform in [0, 1) from the top 53 bits.
inline double to_unit(std::uint64_t x) { return double(x >> 11) * (1.0 / 9007199254740992.0); }

class Rng {
public:
    explicit Rng(std::uint64_t seed) {
        std::uint64_t x = seed;
        for (auto& v : s_) v = splitmix64(x += 0x9E3779B97F4A7C15ull);
    }
    std::uint64_t next() {
        const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
        const std::uint64_t t = s_[1] << 17;
        s_[2] ^= s_[0];
        s_[3] ^= s_[1];
        s_[1] ^= s_[2];
        s_[0] ^= s_[3];
        s_[2] ^= t;
        s_[3] = rotl(s_[3], 45);
        return result;
    }
    double uniform() { return to_unit(next()); }                       // [0, 1)
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    // Standard normal (Box-Muller: both values of a pair are used).
    double gaussian() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        double u1 = uniform();
        if (u1 < 1e-300) u1 = 1e-300;
        const double u2 = uniform();
        const double r = std::sqrt(-2.0 * std::log(u1)), a = 6.283185307179586 * u2;
        spare_ = r * std::sin(a);
        has_spare_ = true;
        return r * std::cos(a);
    }
    // Poisson counts: exact (multiplication method) for small means, normal beyond
    // (at mean 64 the normal approximation's error is far below the noise itself).
    double poisson(double mean) {
        if (!(mean > 0.0)) return 0.0;
        if (mean < 64.0) {
            const double limit = std::exp(-mean);
            double p = uniform();
            int k = 0;
            while (p > limit) {
                p *= uniform();
                ++k;
            }
            return double(k);
        }
        const double v = std::floor(mean + std::sqrt(mean) * gaussian() + 0.5);
        return v < 0.0 ? 0.0 : v;
    }

private:
    static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    std::uint64_t s_[4];
    double spare_ = 0.0;
    bool has_spare_ = false;
};

// Near-Gaussian noise of unit variance from one hash: Irwin-Hall(4) of its 16-bit quarters.
inline double hashed_unit_noise(std::uint64_t h) {
    double u = 0.0;
    for (int q = 0; q < 4; ++q) u += double((h >> (16 * q)) & 0xFFFF) / 65535.0;
    return (u - 2.0) * std::sqrt(3.0);
}

// Smooth value noise in [-1, 1] on a lattice of `cell_mm`, C1 (smoothstep) interpolated.
inline double value_noise(std::uint64_t seed, double x_mm, double y_mm, double z_mm, double cell_mm) {
    const double fx = x_mm / cell_mm, fy = y_mm / cell_mm, fz = z_mm / cell_mm;
    const double ix = std::floor(fx), iy = std::floor(fy), iz = std::floor(fz);
    auto s = [](double t) { return t * t * (3.0 - 2.0 * t); };
    const double tx = s(fx - ix), ty = s(fy - iy), tz = s(fz - iz);
    const auto X = std::int64_t(ix), Y = std::int64_t(iy), Z = std::int64_t(iz);
    auto lat = [&](std::int64_t a, std::int64_t b, std::int64_t c) {
        return 2.0 * to_unit(hash_combine(seed, std::uint64_t(a), std::uint64_t(b), std::uint64_t(c))) - 1.0;
    };
    double v[2][2];
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            v[dz][dy] = lat(X, Y + dy, Z + dz) * (1.0 - tx) + lat(X + 1, Y + dy, Z + dz) * tx;
    const double a = v[0][0] * (1.0 - ty) + v[0][1] * ty;
    const double b = v[1][0] * (1.0 - ty) + v[1][1] * ty;
    return a * (1.0 - tz) + b * tz;
}

}  // namespace lt::sim
