// The three attenuation volumes of the tracker: full, tumour-free, tumour-only.
#include "renderer/scene.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/errors.h"
#include "renderer/attenuation.h"

namespace lt {

namespace {

// Shell around the tumour whose lung voxels give the fill value, and what counts as lung.
constexpr double kShellMm = 5.0;
constexpr float kLungMinHu = -950.0f, kLungMaxHu = -400.0f;
// Fill when the shell holds no lung at all (tumour against the chest wall or mediastinum
// on every side): a typical aerated lung value, so the tumour-free DRR is still "lung".
constexpr float kFallbackLungHu = -800.0f;

void check_same_grid(const VolumeF& hu, const VolumeU8& label) {
    if (hu.grid.size != label.grid.size || label.voxels.size() != hu.voxels.size() ||
        hu.voxels.size() != hu.grid.voxel_count())
        throw UsageError("tumour label grid does not match the CT grid");
}

struct LabelBox {
    std::array<int, 3> lo{0, 0, 0}, hi{-1, -1, -1};
    std::size_t count = 0;
};

LabelBox label_box(const VolumeU8& label) {
    LabelBox b;
    const auto& sz = label.grid.size;
    b.lo = {sz[0], sz[1], sz[2]};
    std::size_t v = 0;
    for (int k = 0; k < sz[2]; ++k)
        for (int j = 0; j < sz[1]; ++j)
            for (int i = 0; i < sz[0]; ++i, ++v)
                if (label.voxels[v]) {
                    ++b.count;
                    b.lo = {std::min(b.lo[0], i), std::min(b.lo[1], j), std::min(b.lo[2], k)};
                    b.hi = {std::max(b.hi[0], i), std::max(b.hi[1], j), std::max(b.hi[2], k)};
                }
    if (b.count == 0) b.lo = {0, 0, 0};
    return b;
}

}  // namespace

float tumor_fill_hu(const VolumeF& hu, const VolumeU8& label) {
    check_same_grid(hu, label);
    const LabelBox box = label_box(label);
    if (box.count == 0) throw UsageError("tumour label is empty");
    const auto& sz = hu.grid.size;
    const glm::dvec3 s = hu.grid.spacing_mm;
    // Offsets within kShellMm (physical distance: direction matrices are orthonormal).
    const int r[3] = {int(std::ceil(kShellMm / s.x)), int(std::ceil(kShellMm / s.y)), int(std::ceil(kShellMm / s.z))};
    std::vector<std::array<int, 3>> offsets;
    for (int dk = -r[2]; dk <= r[2]; ++dk)
        for (int dj = -r[1]; dj <= r[1]; ++dj)
            for (int di = -r[0]; di <= r[0]; ++di) {
                const double d2 = (di * s.x) * (di * s.x) + (dj * s.y) * (dj * s.y) + (dk * s.z) * (dk * s.z);
                if (d2 <= kShellMm * kShellMm) offsets.push_back({di, dj, dk});
            }
    // Mark the shell from the label's surface voxels only (interior ones add nothing new).
    std::array<int, 3> lo, hi;
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(0, box.lo[a] - r[a]);
        hi[a] = std::min(sz[a] - 1, box.hi[a] + r[a]);
    }
    const int wx = hi[0] - lo[0] + 1, wy = hi[1] - lo[1] + 1, wz = hi[2] - lo[2] + 1;
    std::vector<std::uint8_t> shell(std::size_t(wx) * wy * wz, 0);
    auto labelled = [&](int i, int j, int k) {
        return i >= 0 && j >= 0 && k >= 0 && i < sz[0] && j < sz[1] && k < sz[2] && label.at(i, j, k) != 0;
    };
    for (int k = box.lo[2]; k <= box.hi[2]; ++k)
        for (int j = box.lo[1]; j <= box.hi[1]; ++j)
            for (int i = box.lo[0]; i <= box.hi[0]; ++i) {
                if (!label.at(i, j, k)) continue;
                if (labelled(i - 1, j, k) && labelled(i + 1, j, k) && labelled(i, j - 1, k) && labelled(i, j + 1, k) &&
                    labelled(i, j, k - 1) && labelled(i, j, k + 1))
                    continue;
                for (const auto& o : offsets) {
                    const int x = i + o[0], y = j + o[1], z = k + o[2];
                    if (x < lo[0] || y < lo[1] || z < lo[2] || x > hi[0] || y > hi[1] || z > hi[2]) continue;
                    shell[(std::size_t(z - lo[2]) * wy + (y - lo[1])) * wx + (x - lo[0])] = 1;
                }
            }
    double sum = 0.0;
    std::size_t n = 0;
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) {
                if (!shell[(std::size_t(k - lo[2]) * wy + (j - lo[1])) * wx + (i - lo[0])] || label.at(i, j, k)) continue;
                const float v = hu.at(i, j, k);
                if (v >= kLungMinHu && v <= kLungMaxHu) {
                    sum += v;
                    ++n;
                }
            }
    return n > 0 ? float(sum / double(n)) : kFallbackLungHu;
}

VolumeF make_tumor_free_hu(const VolumeF& hu, const VolumeU8& label) {
    const float fill = tumor_fill_hu(hu, label);
    VolumeF out = hu;
    for (std::size_t v = 0; v < out.voxels.size(); ++v)
        if (label.voxels[v]) out.voxels[v] = fill;
    return out;
}

VolumeF make_tumor_only_hu(const VolumeF& hu, const VolumeU8& label) {
    check_same_grid(hu, label);
    VolumeF out(hu.grid, -1000.0f);
    for (std::size_t v = 0; v < out.voxels.size(); ++v)
        if (label.voxels[v]) out.voxels[v] = hu.voxels[v];
    return out;
}

Scene make_scene(const VolumeF& hu, const VolumeU8& label, double mu_water_per_mm) {
    check_same_grid(hu, label);
    const LabelBox box = label_box(label);
    if (box.count == 0) throw UsageError("tumour label is empty");
    Scene s;
    s.tumor_min = box.lo;
    s.tumor_max = box.hi;
    glm::dvec3 sum_ijk(0.0);
    for (int k = box.lo[2]; k <= box.hi[2]; ++k)
        for (int j = box.lo[1]; j <= box.hi[1]; ++j)
            for (int i = box.lo[0]; i <= box.hi[0]; ++i)
                if (label.at(i, j, k)) sum_ijk += glm::dvec3(i, j, k);
    s.tumor_centroid_mm = hu.grid.index_to_world(sum_ijk / double(box.count));
    s.full = make_mu_volume(hu_volume_to_mu(hu, mu_water_per_mm));
    s.tumor_free = make_mu_volume(hu_volume_to_mu(make_tumor_free_hu(hu, label), mu_water_per_mm));
    s.tumor_only = make_mu_volume(hu_volume_to_mu(make_tumor_only_hu(hu, label), mu_water_per_mm));
    return s;
}

}  // namespace lt
