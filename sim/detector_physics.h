// What makes a CBCT projection differ from a DRR: an effective beam energy (bone contrast
// unlike the CT's), beam hardening, low-frequency scatter, detector blur, a flat-field
// residual, Poisson quantum and electronic noise, then the log transform back to line
// integrals.
#pragma once
#include <cstdint>

#include "core/image.h"
#include "sim/rng.h"

namespace lt::sim {

// HU -> mu (1/mm) at the CBCT's effective energy. Soft tissue follows the CT's water line
// scaled by soft_scale; above bone_threshold_hu the slope is bone_scale times steeper
// (a softer beam sees bone relatively denser than the CT did).
struct EnergyModel {
    double mu_water_per_mm = 0.0193;
    double soft_scale = 0.98;
    double bone_scale = 1.35;
    double bone_threshold_hu = 100.0;
    float mu(double hu) const;
};

struct DetectorParams {
    double photons_per_pixel = 3.0e4;  // unattenuated counts I0 per pixel
    double spr = 0.2;                  // scatter-to-primary ratio (of the blurred primary)
    double scatter_sigma_mm = 40.0;    // scatter kernel width on the detector
    double blur_px = 0.6;              // detector (scintillator) Gaussian sigma, pixels
    double gain_error = 0.01;          // flat-field residual (relative, smooth)
    double beam_hardening = 0.012;     // polychromatic beam: effective p' = p − b·p² (p in mu·mm)
    double electronic_noise = 2.0;     // additive Gaussian read-out noise, sigma in counts
    bool noise = true;
};

class DetectorModel {
public:
    DetectorModel(const DetectorParams& p, int cols, int rows, double pixel_mm, std::uint64_t seed);
    // Line integrals in, measured line integrals −ln(counts/I0) out.
    ImageF measure(const ImageF& line_integral, Rng& rng) const;
    const ImageF& gain() const { return gain_; }

private:
    DetectorParams p_;
    int cols_, rows_;
    double pixel_mm_;
    ImageF gain_;  // 1 + residual
};

// Separable Gaussian blur, edges replicated; sigma <= 0 returns the input.
ImageF gaussian_blur(const ImageF& img, double sigma_px);

}  // namespace lt::sim
