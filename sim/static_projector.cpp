#include "sim/static_projector.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/parallel.h"

namespace lt::sim {

StaticProjector::StaticProjector(const VolumeF& mu, double step_vox) : grid_(mu.grid) {
    if (grid_.direction != glm::dmat3(1.0)) throw UsageError("StaticProjector needs an axis-aligned grid");
    const auto& s = grid_.size;
    // One zero voxel below, two above: trilinear sampling anywhere in [-1, n] needs no checks.
    nx_ = s[0] + 3;
    ny_ = s[1] + 3;
    nz_ = s[2] + 3;
    data_.assign(std::size_t(nx_) * ny_ * nz_, 0.0f);
    int lo[3] = {s[0], s[1], s[2]}, hi[3] = {-1, -1, -1};
    for (int k = 0; k < s[2]; ++k)
        for (int j = 0; j < s[1]; ++j)
            for (int i = 0; i < s[0]; ++i) {
                const float v = mu.at(i, j, k);
                if (v == 0.0f) continue;
                data_[(std::size_t(k + 1) * ny_ + (j + 1)) * nx_ + (i + 1)] = v;
                lo[0] = std::min(lo[0], i), hi[0] = std::max(hi[0], i);
                lo[1] = std::min(lo[1], j), hi[1] = std::max(hi[1], j);
                lo[2] = std::min(lo[2], k), hi[2] = std::max(hi[2], k);
            }
    // Trilinear support of the non-zero voxels reaches one voxel beyond them.
    for (int a = 0; a < 3; ++a) {
        box_lo_[a] = lo[a] - 1.0;
        box_hi_[a] = hi[a] + 1.0;
    }
    step_mm_ = step_vox * std::min({grid_.spacing_mm.x, grid_.spacing_mm.y, grid_.spacing_mm.z});
}

namespace {

// Trilinear sample at padded index coordinates (x, y, z >= 0, inside the padding).
[[gnu::always_inline]] inline float trilinear(const float* data, std::size_t sy, std::size_t sz, float x, float y,
                                              float z) {
    const int i = int(x), j = int(y), k = int(z);
    const float fx = x - float(i), fy = y - float(j), fz = z - float(k);
    const float* p = data + std::size_t(k) * sz + std::size_t(j) * sy + std::size_t(i);
    const float c00 = p[0] + fx * (p[1] - p[0]);
    const float c10 = p[sy] + fx * (p[sy + 1] - p[sy]);
    const float c01 = p[sz] + fx * (p[sz + 1] - p[sz]);
    const float c11 = p[sz + sy] + fx * (p[sz + sy + 1] - p[sz + sy]);
    const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
}

}  // namespace

double StaticProjector::integrate(const glm::dvec3& a_mm, const glm::dvec3& b_mm) const {
    if (box_hi_.x < box_lo_.x) return 0.0;
    // In index space the path is a straight line; clip it to the support box (slabs).
    const glm::dvec3 a = grid_.world_to_index(a_mm), b = grid_.world_to_index(b_mm);
    const glm::dvec3 d = b - a;
    double t0 = 0.0, t1 = 1.0;
    for (int ax = 0; ax < 3; ++ax) {
        if (std::abs(d[ax]) < 1e-15) {
            if (a[ax] < box_lo_[ax] || a[ax] > box_hi_[ax]) return 0.0;
            continue;
        }
        double u0 = (box_lo_[ax] - a[ax]) / d[ax], u1 = (box_hi_[ax] - a[ax]) / d[ax];
        if (u0 > u1) std::swap(u0, u1);
        t0 = std::max(t0, u0);
        t1 = std::min(t1, u1);
    }
    if (t1 <= t0) return 0.0;
    const double length_mm = glm::length(b_mm - a_mm) * (t1 - t0);
    const int n = std::max(1, int(std::ceil(length_mm / step_mm_)));
    const double h = (t1 - t0) / n;  // uniform steps, midpoints: exact for linear profiles
    // Padded coordinates (+1), clamped into the valid sampling range against rounding.
    const glm::dvec3 p0 = a + d * (t0 + 0.5 * h) + 1.0, dp = d * h;
    const float lim_x = float(nx_ - 2) - 1e-3f, lim_y = float(ny_ - 2) - 1e-3f, lim_z = float(nz_ - 2) - 1e-3f;
    float x = float(p0.x), y = float(p0.y), z = float(p0.z);
    const float dx = float(dp.x), dy = float(dp.y), dz = float(dp.z);
    const float* data = data_.data();
    const std::size_t sy = std::size_t(nx_), sz = std::size_t(nx_) * ny_;
    double sum = 0.0;
    float partial = 0.0f;
    for (int s = 0; s < n; ++s) {
        partial += trilinear(data, sy, sz, std::clamp(x, 0.0f, lim_x), std::clamp(y, 0.0f, lim_y), std::clamp(z, 0.0f, lim_z));
        if ((s & 63) == 63) {  // float partial sums, double total: keeps rounding small
            sum += partial;
            partial = 0.0f;
        }
        x += dx;
        y += dy;
        z += dz;
    }
    sum += partial;
    return sum * (length_mm / n);
}

ImageF StaticProjector::project(const ViewGeometry& view) const {
    ImageF img(view.cols, view.rows, 0.0f);
    for (int r = 0; r < view.rows; ++r)
        for (int c = 0; c < view.cols; ++c)
            img.at(c, r) = float(integrate(view.source_mm, view.pixel_to_world(c, r)));
    return img;
}

VolumeF downsample_mean(const VolumeF& v, int fxy, int fz) {
    if (fxy < 1 || fz < 1) throw UsageError("downsample factor must be >= 1");
    GridGeometry g = v.grid;
    const auto& s = v.grid.size;
    g.size = {(s[0] + fxy - 1) / fxy, (s[1] + fxy - 1) / fxy, (s[2] + fz - 1) / fz};
    g.spacing_mm = v.grid.spacing_mm * glm::dvec3(fxy, fxy, fz);
    // The coarse voxel's centre is the mean of its fine voxel centres (full blocks).
    g.origin_mm = v.grid.index_to_world(glm::dvec3(0.5 * (fxy - 1), 0.5 * (fxy - 1), 0.5 * (fz - 1)));
    VolumeF out(g, 0.0f);
    parallel_for(g.size[2], [&](int kb, int ke) {
        for (int K = kb; K < ke; ++K)
            for (int J = 0; J < g.size[1]; ++J)
                for (int I = 0; I < g.size[0]; ++I) {
                    double sum = 0.0;
                    int n = 0;
                    for (int k = K * fz; k < std::min(s[2], K * fz + fz); ++k)
                        for (int j = J * fxy; j < std::min(s[1], J * fxy + fxy); ++j)
                            for (int i = I * fxy; i < std::min(s[0], I * fxy + fxy); ++i) {
                                sum += v.at(i, j, k);
                                ++n;
                            }
                    out.at(I, J, K) = float(sum / n);
                }
    }, 4);
    return out;
}

ImageF upsample_binned(const ImageF& b, int f, int cols, int rows) {
    ImageF out(cols, rows, 0.0f);
    const double off = 0.5 * (f - 1);
    for (int r = 0; r < rows; ++r) {
        const double y = std::clamp((r - off) / f, 0.0, double(b.height - 1));
        const int y0 = std::min(int(y), b.height - 1), y1 = std::min(y0 + 1, b.height - 1);
        const float wy = float(y - y0);
        for (int c = 0; c < cols; ++c) {
            const double x = std::clamp((c - off) / f, 0.0, double(b.width - 1));
            const int x0 = std::min(int(x), b.width - 1), x1 = std::min(x0 + 1, b.width - 1);
            const float wx = float(x - x0);
            const float top = b.at(x0, y0) + wx * (b.at(x1, y0) - b.at(x0, y0));
            const float bot = b.at(x0, y1) + wx * (b.at(x1, y1) - b.at(x0, y1));
            out.at(c, r) = top + wy * (bot - top);
        }
    }
    return out;
}

}  // namespace lt::sim
