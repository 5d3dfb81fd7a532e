// The DRR contract's shared parts: the checks and the ray set-up of every projector.
#include "renderer/drr.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/errors.h"
#include "core/parallel.h"

namespace lt {

std::string to_string(DrrMethod m) {
    switch (m) {
        case DrrMethod::Exact: return "exact";
        case DrrMethod::Trilinear: return "trilinear";
        case DrrMethod::Slices: return "slices";
    }
    return "?";
}

MuVolume make_mu_volume(VolumeF mu) {
    MuVolume out;
    const auto& sz = mu.grid.size;
    if (sz[0] < 1 || sz[1] < 1 || sz[2] < 1 || mu.voxels.size() != mu.grid.voxel_count())
        throw UsageError("attenuation volume: size does not match its voxel data");
    std::array<int, 3> lo{sz[0], sz[1], sz[2]}, hi{-1, -1, -1};
    std::size_t v = 0;
    for (int k = 0; k < sz[2]; ++k)
        for (int j = 0; j < sz[1]; ++j) {
            int row_lo = sz[0], row_hi = -1;
            for (int i = 0; i < sz[0]; ++i, ++v) {
                const float m = mu.voxels[v];
                if (!(m >= 0.0f) || !std::isfinite(m))
                    throw UsageError("attenuation volume: negative or non-finite mu at voxel " + std::to_string(i) +
                                     "," + std::to_string(j) + "," + std::to_string(k));
                if (m > 0.0f) {
                    row_lo = std::min(row_lo, i);
                    row_hi = i;
                }
            }
            if (row_hi >= 0) {
                lo[0] = std::min(lo[0], row_lo);
                hi[0] = std::max(hi[0], row_hi);
                lo[1] = std::min(lo[1], j);
                hi[1] = std::max(hi[1], j);
                lo[2] = std::min(lo[2], k);
                hi[2] = std::max(hi[2], k);
            }
        }
    out.mu = std::move(mu);
    if (hi[0] >= 0) {
        out.nz_min = lo;
        out.nz_max = hi;
    }
    compute_block_occupancy(out);
    return out;
}

void compute_block_occupancy(MuVolume& v) {
    v.block_occupied.clear();
    v.blocks = {0, 0, 0};
    if (v.kept_size[0] != 0 || !v.built() || v.empty()) return;
    const std::array<int, 3>& n = v.mu.grid.size;
    constexpr int B = MuVolume::kBlockVox;
    const std::array<int, 3> nb{(n[0] + B - 1) / B, (n[1] + B - 1) / B, (n[2] + B - 1) / B};
    std::vector<std::uint8_t> occ(std::size_t(nb[0]) * nb[1] * nb[2], 0);
    const float* mu = v.mu.voxels.data();
    parallel_for(nb[2], [&](int b0, int b1) {
        for (int k = b0 * B; k < std::min(n[2], b1 * B); ++k)
            for (int j = 0; j < n[1]; ++j) {
                const float* row = mu + (std::size_t(k) * n[1] + j) * std::size_t(n[0]);
                std::uint8_t* orow = occ.data() + (std::size_t(k / B) * nb[1] + j / B) * std::size_t(nb[0]);
                for (int i = 0; i < n[0]; ++i)
                    if (row[i] > 0.0f) orow[i / B] = 1;
            }
    }, 1);
    std::size_t occupied = 0;
    for (const std::uint8_t o : occ) occupied += o;
    // Skipping pays only where most blocks are empty: measured on the clinical CT, the bone
    // (17 % of 16^3 blocks) renders 40 % faster, the tumour-free body (43 %) 5 % slower.
    if (double(occupied) > kMaxOccupiedBlockShare * double(occ.size())) return;
    v.block_occupied = std::move(occ);
    v.blocks = nb;
}

void renderer_read_box(const std::array<int, 3>& n, const std::array<int, 3>& nz_min, const std::array<int, 3>& nz_max,
                       std::array<int, 3>& lo, std::array<int, 3>& size) {
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(0, nz_min[a] - 1);
        size[a] = std::max(1, std::min(n[a] - 1, nz_max[a] + 2) - lo[a] + 1);
    }
}

void check_source_outside(const GridGeometry& grid, const ViewGeometry& view) {
    const glm::dvec3 s = grid.world_to_index(view.source_mm);
    for (int a = 0; a < 3; ++a)
        if (!(s[a] > -0.5 && s[a] < grid.size[a] - 0.5)) return;
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "the X-ray source (%.1f, %.1f, %.1f) mm is inside the CT volume: check sad_mm and the isocentre",
                  view.source_mm.x, view.source_mm.y, view.source_mm.z);
    throw UsageError(msg);
}

RectI checked_drr_roi(const ViewGeometry& view, const RectI& roi_in, const char* who) {
    const RectI detector{0, 0, view.cols, view.rows};
    const RectI roi = roi_in.empty() ? detector : roi_in;
    if (!detector.contains(roi))
        throw UsageError(std::string(who) + " ROI " + std::to_string(roi.x) + "," + std::to_string(roi.y) + "," +
                         std::to_string(roi.w) + "," + std::to_string(roi.h) + " is not inside the " +
                         std::to_string(view.cols) + "x" + std::to_string(view.rows) + " detector");
    return roi;
}

void check_drr_step(double step_vox) {
    if (!(step_vox >= 1e-3 && step_vox <= 8.0))
        throw UsageError("trilinear DRR step " + std::to_string(step_vox) + " voxels: must be in [0.001, 8]");
}

IndexBox trilinear_clip_box(const std::array<int, 3>& n, const std::array<int, 3>& nz_min,
                            const std::array<int, 3>& nz_max) {
    IndexBox b;
    for (int a = 0; a < 3; ++a) {
        // Beyond one voxel outside the non-zero box the interpolant only mixes zeros.
        b.lo[a] = std::max(-0.5, nz_min[a] - 1.0);
        b.hi[a] = std::min(n[a] - 0.5, nz_max[a] + 1.0);
    }
    return b;
}

ViewInIndex view_in_index(const GridGeometry& grid, const ViewGeometry& view, int c0, int r0) {
    ViewInIndex v;
    const glm::dmat3 to_index_linear = glm::transpose(grid.direction);
    v.du_w = view.pixel_u_mm * view.u_axis;
    v.dv_w = view.pixel_v_mm * view.v_axis;
    v.p00_w = view.pixel_to_world(double(c0), double(r0));
    v.rel00_w = v.p00_w - view.source_mm;
    v.src_i = grid.world_to_index(view.source_mm);
    v.p00_i = grid.world_to_index(v.p00_w);
    v.du_i = (to_index_linear * v.du_w) / grid.spacing_mm;
    v.dv_i = (to_index_linear * v.dv_w) / grid.spacing_mm;
    return v;
}

double min_spacing_mm(const GridGeometry& grid) {
    const glm::dvec3& s = grid.spacing_mm;
    return std::min(s.x, std::min(s.y, s.z));
}

}  // namespace lt
