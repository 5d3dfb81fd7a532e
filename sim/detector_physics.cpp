#include "sim/detector_physics.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace lt::sim {

float EnergyModel::mu(double hu) const {
    double rel = 1.0 + std::min(hu, bone_threshold_hu) / 1000.0;
    if (hu > bone_threshold_hu) rel += bone_scale * (hu - bone_threshold_hu) / 1000.0;
    const double m = mu_water_per_mm * soft_scale * rel;
    return m > 0.0 ? float(m) : 0.0f;
}

ImageF gaussian_blur(const ImageF& img, double sigma) {
    if (!(sigma > 0.0) || img.empty()) return img;
    const int rad = std::max(1, int(std::ceil(3.0 * sigma)));
    std::vector<float> k(2 * rad + 1);
    double sum = 0.0;
    for (int i = -rad; i <= rad; ++i) sum += k[i + rad] = float(std::exp(-0.5 * i * i / (sigma * sigma)));
    for (auto& v : k) v = float(v / sum);
    const int w = img.width, h = img.height;
    ImageF tmp(w, h), out(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float s = 0.0f;
            for (int i = -rad; i <= rad; ++i) s += k[i + rad] * img.at(std::clamp(x + i, 0, w - 1), y);
            tmp.at(x, y) = s;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float s = 0.0f;
            for (int i = -rad; i <= rad; ++i) s += k[i + rad] * tmp.at(x, std::clamp(y + i, 0, h - 1));
            out.at(x, y) = s;
        }
    return out;
}

DetectorModel::DetectorModel(const DetectorParams& p, int cols, int rows, double pixel_mm, std::uint64_t seed)
    : p_(p), cols_(cols), rows_(rows), pixel_mm_(pixel_mm), gain_(cols, rows, 1.0f) {
    // The flat field of the day does not match this acquisition exactly: a smooth
    // residual (lattice ~80 mm) plus faint per-column gain differences of the panel.
    if (p.gain_error > 0.0) {
        const std::uint64_t s = hash_combine(seed, 0x6A1u);
        for (int r = 0; r < rows; ++r)
            for (int c = 0; c < cols; ++c) {
                const double col = 0.15 * (2.0 * to_unit(hash_combine(s, std::uint64_t(c))) - 1.0);
                const double smooth = value_noise(s, c * pixel_mm, r * pixel_mm, 0.0, 80.0);
                gain_.at(c, r) = float(1.0 + p.gain_error * (smooth + col));
            }
    }
}

ImageF DetectorModel::measure(const ImageF& p, Rng& rng) const {
    const int w = p.width, h = p.height;
    ImageF primary(w, h);
    // Beam hardening: thick paths see a harder, less attenuated beam (capped where the
    // quadratic would turn over, far beyond thorax line integrals).
    const double bh = p_.beam_hardening;
    const double p_turn = bh > 0.0 ? 0.5 / bh : 1e30;
    for (std::size_t i = 0; i < p.px.size(); ++i) {
        const double li = std::min(double(p.px[i]), p_turn);
        primary.px[i] = float(std::exp(-(li - bh * li * li)));
    }
    ImageF total = primary;
    if (p_.spr > 0.0) {
        // Scatter is very low-frequency: blur a block-averaged copy and interpolate back.
        const double sigma_px = p_.scatter_sigma_mm / pixel_mm_;
        const int blk = std::max(1, int(sigma_px / 4.0));
        const int bw = (w + blk - 1) / blk, bh = (h + blk - 1) / blk;
        ImageF coarse(bw, bh, 0.0f);
        for (int by = 0; by < bh; ++by)
            for (int bx = 0; bx < bw; ++bx) {
                double s = 0.0;
                int n = 0;
                for (int y = by * blk; y < std::min(h, by * blk + blk); ++y)
                    for (int x = bx * blk; x < std::min(w, bx * blk + blk); ++x) {
                        s += primary.at(x, y);
                        ++n;
                    }
                coarse.at(bx, by) = float(s / n);
            }
        coarse = gaussian_blur(coarse, sigma_px / blk);
        for (int y = 0; y < h; ++y) {
            const double fy = std::clamp((y + 0.5) / blk - 0.5, 0.0, double(bh - 1));
            const int y0 = int(fy), y1 = std::min(y0 + 1, bh - 1);
            const double wy = fy - y0;
            for (int x = 0; x < w; ++x) {
                const double fx = std::clamp((x + 0.5) / blk - 0.5, 0.0, double(bw - 1));
                const int x0 = int(fx), x1 = std::min(x0 + 1, bw - 1);
                const double wx = fx - x0;
                const double v = (1 - wy) * ((1 - wx) * coarse.at(x0, y0) + wx * coarse.at(x1, y0)) +
                                 wy * ((1 - wx) * coarse.at(x0, y1) + wx * coarse.at(x1, y1));
                total.at(x, y) += float(p_.spr * v);
            }
        }
    }
    total = gaussian_blur(total, p_.blur_px);
    ImageF out(w, h);
    const double i0 = p_.photons_per_pixel;
    for (std::size_t i = 0; i < total.px.size(); ++i) {
        const double expected = double(total.px[i]) * gain_.px[i];
        double rel = expected;
        if (p_.noise) {
            double counts = rng.poisson(i0 * expected);
            if (p_.electronic_noise > 0.0) counts += p_.electronic_noise * rng.gaussian();
            rel = std::max(counts, 0.5) / i0;  // 0 counts (or below): half a photon
        }
        out.px[i] = float(-std::log(std::max(rel, 1e-30)));
    }
    return out;
}

}  // namespace lt::sim
