// The planning CT is another scan of the patient: the CT scanner's own HU calibration (its
// effective energy weights bone and soft tissue unlike the CBCT's), a smoother reconstruction
// kernel, and its own noise realisation (correlated by that kernel).
#pragma once
#include <cstdint>

#include "core/volume.h"

namespace lt::sim {

struct PlanningScanParams {
    double soft_gain = 1.02;          // HU below bone_threshold_hu scale by this
    double bone_gain = 0.88;          // HU above it rise this much less steeply than the true ones
    double bone_threshold_hu = 100.0;
    double kernel_sigma_mm = 0.9;     // Gaussian reconstruction kernel
    double noise_hu = 10.0;           // image noise (sigma) after the kernel
};

// HU the planning scanner writes for tissue of true HU `hu` (before kernel and noise).
double planning_ct_hu(double hu, const PlanningScanParams& p);
// Gaussian taps (normalised) of sigma_vox, radius ceil(3 sigma); {1} for sigma <= 0.
std::vector<double> gaussian_taps(double sigma_vox);
// Separable Gaussian blur (edges replicated), sigma per axis in mm.
void blur_volume(VolumeF& v, double sigma_mm);
// The planning CT of the true anatomy `true_hu` (noise-free HU, the tumour at planning):
// calibration, then white noise scaled so that after the kernel its sigma is noise_hu, then
// the kernel, then integer HU. Air (HU <= -999 in the truth) gets no noise.
VolumeF planning_ct(const VolumeF& true_hu, const PlanningScanParams& p, std::uint64_t seed);

}  // namespace lt::sim
