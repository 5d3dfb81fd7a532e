// The three attenuation volumes of the tracker: full, tumour-free, tumour-only.
#include "renderer/scene.h"

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/huge_pages.h"
#include "core/parallel.h"
#include "renderer/attenuation.h"
#include "renderer/breathing_region.h"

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

namespace {

// The label's box and centroid; the volumes are left to the caller.
Scene scene_without_volumes(const VolumeF& hu, const VolumeU8& label) {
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
    return s;
}

// Inclusive box of voxels with mu > 0, grown voxel by voxel.
struct NzBox {
    std::array<int, 3> lo{INT_MAX, INT_MAX, INT_MAX}, hi{-1, -1, -1};
    void add(int i, int j, int k) {
        lo = {std::min(lo[0], i), std::min(lo[1], j), std::min(lo[2], k)};
        hi = {std::max(hi[0], i), std::max(hi[1], j), std::max(hi[2], k)};
    }
    void add(const NzBox& b) {
        if (b.hi[0] < 0) return;
        add(b.lo[0], b.lo[1], b.lo[2]);
        add(b.hi[0], b.hi[1], b.hi[2]);
    }
};

// mu of `hu` over the box [lo, lo+size) of the grid, HU of labelled voxels replaced by
// `label_hu` (the tumour-free volume) or of unlabelled ones by -1000 (the tumour-only one), in
// one parallel pass that also finds the non-zero box: the values of make_scene's volumes.
MuVolume convert_box(const VolumeF& hu, const VolumeU8& label, bool keep_label, float label_hu,
                     const std::array<int, 3>& lo, const std::array<int, 3>& size, double mu_water_per_mm) {
    MuVolume m;
    m.mu.grid = hu.grid;
    m.mu.voxels = huge_vector(std::size_t(size[0]) * std::size_t(size[1]) * std::size_t(size[2]), 0.0f);
    const bool whole = lo == std::array<int, 3>{0, 0, 0} && size == hu.grid.size;
    if (!whole) {
        m.kept_min = lo;
        m.kept_size = size;
    }
    std::vector<NzBox> slabs(static_cast<std::size_t>(size[2]));
    parallel_for(size[2], [&](int z0, int z1) {
        for (int z = z0; z < z1; ++z) {
            NzBox& b = slabs[std::size_t(z)];
            const int k = lo[2] + z;
            for (int j = lo[1]; j < lo[1] + size[1]; ++j) {
                const std::size_t src = (std::size_t(k) * std::size_t(hu.grid.size[1]) + std::size_t(j)) * std::size_t(hu.grid.size[0]);
                float* out = m.mu.voxels.data() + (std::size_t(z) * std::size_t(size[1]) + std::size_t(j - lo[1])) * std::size_t(size[0]);
                int first = INT_MAX, last = -1;  // the row's non-zero voxels
                bool finite = true;
                for (int i = lo[0]; i < lo[0] + size[0]; ++i) {
                    const bool labelled = label.voxels[src + std::size_t(i)] != 0;
                    const float h = keep_label ? (labelled ? hu.voxels[src + std::size_t(i)] : -1000.0f)
                                               : (labelled ? label_hu : hu.voxels[src + std::size_t(i)]);
                    const float v = hu_to_mu(h, mu_water_per_mm);
                    finite = finite && v <= FLT_MAX;  // hu_to_mu is >= 0 (NaN HU gives 0)
                    out[i - lo[0]] = v;
                    if (v > 0.0f) {
                        first = std::min(first, i);
                        last = i;
                    }
                }
                if (!finite) throw UsageError("attenuation volume: non-finite mu in row " + std::to_string(j) + " of slice " + std::to_string(k));
                if (last >= 0) {
                    b.add(first, j, k);
                    b.add(last, j, k);
                }
            }
        }
    }, 2);
    NzBox all;
    for (const NzBox& b : slabs) all.add(b);
    if (all.hi[0] >= 0) {
        m.nz_min = all.lo;
        m.nz_max = all.hi;
    }
    compute_block_occupancy(m);
    return m;
}

}  // namespace

Scene make_scene(const VolumeF& hu, const VolumeU8& label, double mu_water_per_mm, bool with_breathing) {
    Scene s = scene_without_volumes(hu, label);
    s.full = make_mu_volume(hu_volume_to_mu(hu, mu_water_per_mm));
    s.tumor_free = make_mu_volume(hu_volume_to_mu(make_tumor_free_hu(hu, label), mu_water_per_mm));
    s.tumor_only = make_mu_volume(hu_volume_to_mu(make_tumor_only_hu(hu, label), mu_water_per_mm));
    if (with_breathing) {
        const std::vector<std::uint8_t> region = breathing_region_of(s.tumor_free, label, mu_water_per_mm);
        s.breathing = make_breathing_volume(s.tumor_free, mu_water_per_mm, kStaticAnatomyHu, region.empty() ? nullptr : &region);
    }
    return s;
}

std::vector<std::uint8_t> breathing_region_of(const MuVolume& tumor_free, const VolumeU8& label, double mu_water_per_mm) {
    if (!tumor_free.built() || tumor_free.kept_size[0] != 0) throw std::logic_error("breathing region of a partial tumour-free volume");
    std::vector<std::uint8_t> region = breathing_region(tumor_free.mu, mu_water_per_mm);
    std::size_t in = 0, labelled = 0;
    for (std::size_t i = 0; i < region.size() && i < label.voxels.size(); ++i)
        if (label.voxels[i]) ++labelled, in += region[i];
    if (!(2 * in > labelled)) region.clear();
    return region;
}

MuVolume make_breathing_volume(const MuVolume& tumor_free, double mu_water_per_mm, double min_hu,
                               const std::vector<std::uint8_t>* region) {
    if (region && region->size() != tumor_free.mu.voxels.size()) throw std::logic_error("breathing region of another grid");
    if (!tumor_free.built() || tumor_free.kept_size[0] != 0) throw std::logic_error("breathing volume of a partial tumour-free volume");
    const VolumeF& tf = tumor_free.mu;
    const std::array<int, 3> n = tf.grid.size;
    const float lo = float(mu_water_per_mm * (1.0 + min_hu / 1000.0));
    // What the breathing part (tumor_free - bone) holds where the bone is: its surroundings,
    // grown inward from the bone's surface a few voxels (a rib in lung becomes lung), water
    // deeper in. A part with holes (or ribs' ghosts) at the bone would move the bone's outline.
    std::vector<float> fill = huge_vector(tf.voxels.size(), 0.0f);
    std::vector<char> known = huge_vector(tf.voxels.size(), char(0));
    for (std::size_t i = 0; i < fill.size(); ++i) {
        known[i] = !(tf.voxels[i] >= lo);
        fill[i] = known[i] ? tf.voxels[i] : 0.0f;
    }
    const std::ptrdiff_t step[3] = {1, n[0], std::ptrdiff_t(n[0]) * n[1]};
    std::vector<std::size_t> todo, next, front;
    for (std::size_t v = 0; v < known.size(); ++v)
        if (!known[v]) todo.push_back(v);
    std::vector<float> value;
    for (int sweep = 0; sweep < 4 && !todo.empty(); ++sweep) {
        front.clear();
        value.clear();
        next.clear();
        for (const std::size_t v : todo) {
            const int at[3] = {int(v % n[0]), int((v / n[0]) % n[1]), int(v / (std::size_t(n[0]) * n[1]))};
            double sum = 0.0;
            int cnt = 0;
            for (int a = 0; a < 3; ++a)
                for (int d = -1; d <= 1; d += 2) {
                    if (at[a] + d < 0 || at[a] + d >= n[a]) continue;
                    const std::size_t w = std::size_t(std::ptrdiff_t(v) + d * step[a]);
                    if (known[w]) sum += fill[w], ++cnt;
                }
            if (cnt) {
                front.push_back(v);
                value.push_back(float(sum / cnt));
            } else {
                next.push_back(v);
            }
        }
        for (std::size_t q = 0; q < front.size(); ++q) fill[front[q]] = value[q], known[front[q]] = 1;
        todo.swap(next);
    }
    // What breathes, in place of the fill (one CT-sized buffer fewer to fault in: issue #15): less
    // the bone's excess (at most the voxel), nothing outside the region. Sparse (the lungs: about 9 %
    // of a clinical CT's voxels), so its DRR skips the empty blocks.
    for (std::size_t i = 0; i < fill.size(); ++i) {
        if (region && !(*region)[i]) {
            fill[i] = 0.0f;
            continue;
        }
        const float soft = known[i] ? fill[i] : float(mu_water_per_mm);
        fill[i] = tf.voxels[i] >= lo ? std::min(tf.voxels[i], soft) : tf.voxels[i];
    }
    VolumeF mu;
    mu.grid = tf.grid;
    mu.voxels = std::move(fill);
    return make_mu_volume(std::move(mu));
}

Scene make_tracking_scene(const VolumeF& hu, const VolumeU8& label, double mu_water_per_mm, bool with_breathing) {
    Scene s = scene_without_volumes(hu, label);
    s.full.mu.grid = hu.grid;  // geometry only: the tracker never projects the full CT
    s.full.kept_size = {0, 0, 0};
    s.tumor_free = convert_box(hu, label, false, tumor_fill_hu(hu, label), {0, 0, 0}, hu.grid.size, mu_water_per_mm);
    // Zero outside the label: converted over the label's box only, then kept over what the
    // renderers read around its non-zero box.
    std::array<int, 3> size;
    for (int a = 0; a < 3; ++a) size[a] = s.tumor_max[a] - s.tumor_min[a] + 1;
    MuVolume only = convert_box(hu, label, true, 0.0f, s.tumor_min, size, mu_water_per_mm);
    std::array<int, 3> lo, kept;
    if (only.empty()) {
        lo = s.tumor_min;
        kept = size;
    } else {
        renderer_read_box(hu.grid.size, only.nz_min, only.nz_max, lo, kept);
    }
    s.tumor_only = convert_box(hu, label, true, 0.0f, lo, kept, mu_water_per_mm);
    if (with_breathing) {
        const std::vector<std::uint8_t> region = breathing_region_of(s.tumor_free, label, mu_water_per_mm);
        s.breathing = make_breathing_volume(s.tumor_free, mu_water_per_mm, kStaticAnatomyHu, region.empty() ? nullptr : &region);
    }
    return s;
}

Scene placed_scene(Scene s, const VolumeF& hu, const VolumeU8& label) {
    const GridGeometry& was = s.tumor_free.mu.grid;
    if (hu.grid.size != was.size || glm::length(hu.grid.spacing_mm - was.spacing_mm) > 1e-9)
        throw std::logic_error("placed_scene: the CT's voxels are not the scene's");
    Scene placed = scene_without_volumes(hu, label);
    if (placed.tumor_min != s.tumor_min || placed.tumor_max != s.tumor_max)
        throw std::logic_error("placed_scene: the label is not the scene's");
    for (MuVolume* v : {&s.full, &s.tumor_free, &s.tumor_only, &s.breathing}) v->mu.grid = hu.grid;
    s.tumor_centroid_mm = placed.tumor_centroid_mm;
    return s;
}

}  // namespace lt
