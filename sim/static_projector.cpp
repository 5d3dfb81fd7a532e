#include "sim/static_projector.h"

#include <algorithm>
#include <cmath>
#include <mutex>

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
    std::mutex box_mutex;
    parallel_for(s[2], [&](int kb, int ke) {
        int clo[3] = {s[0], s[1], s[2]}, chi[3] = {-1, -1, -1};
        for (int k = kb; k < ke; ++k)
            for (int j = 0; j < s[1]; ++j)
                for (int i = 0; i < s[0]; ++i) {
                    const float v = mu.at(i, j, k);
                    if (v == 0.0f) continue;
                    data_[(std::size_t(k + 1) * ny_ + (j + 1)) * nx_ + (i + 1)] = v;
                    clo[0] = std::min(clo[0], i), chi[0] = std::max(chi[0], i);
                    clo[1] = std::min(clo[1], j), chi[1] = std::max(chi[1], j);
                    clo[2] = std::min(clo[2], k), chi[2] = std::max(chi[2], k);
                }
        const std::lock_guard<std::mutex> lock(box_mutex);
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], clo[a]), hi[a] = std::max(hi[a], chi[a]);
    }, 4);
    // Trilinear support of the non-zero voxels reaches one voxel beyond them.
    for (int a = 0; a < 3; ++a) {
        box_lo_[a] = lo[a] - 1.0;
        box_hi_[a] = hi[a] + 1.0;
        nz_lo_[a] = lo[a];
        nz_hi_[a] = hi[a];
    }
    // Slice-major copies: axis 0 slices hold (j, k), axis 1 (i, k), axis 2 (i, j); one zero
    // voxel below and two above in-slice, so bilinear sampling needs no bounds checks.
    static constexpr int kP[3] = {1, 0, 0}, kQ[3] = {2, 2, 1};
    for (int a = 0; a < 3; ++a) {
        SliceStack& st = stacks_[a];
        st.np = s[kP[a]] + 3;
        st.nq = s[kQ[a]] + 3;
        st.data.assign(std::size_t(st.np) * st.nq * s[a], 0.0f);
        parallel_for(s[2], [&](int kb, int ke) {  // each voxel has its own place: no races
            for (int k = kb; k < ke; ++k)
                for (int j = 0; j < s[1]; ++j)
                    for (int i = 0; i < s[0]; ++i) {
                        const int idx[3] = {i, j, k};
                        st.data[(std::size_t(idx[a]) * st.nq + (idx[kQ[a]] + 1)) * st.np + (idx[kP[a]] + 1)] = mu.at(i, j, k);
                    }
        }, 4);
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
    if (nz_hi_[0] < nz_lo_[0]) return img;
    static constexpr int kP[3] = {1, 0, 0}, kQ[3] = {2, 2, 1};
    struct RaySetup {
        float u0, du, w0, dw;  // padded in-slice coordinates at slice 0, and per slice
        int s0, s1;            // slices crossed (inclusive)
        int pixel;
        float weight_mm;       // path length per slice
    };
    std::array<std::vector<RaySetup>, 3> groups;
    const glm::dvec3 o = grid_.world_to_index(view.source_mm);
    for (int r = 0; r < view.rows; ++r)
        for (int c = 0; c < view.cols; ++c) {
            const glm::dvec3 end_mm = view.pixel_to_world(c, r);
            const glm::dvec3 d = grid_.world_to_index(end_mm) - o;
            int a = 0;  // major axis in index units: in-slice steps stay below one voxel
            if (std::abs(d.y) > std::abs(d[a])) a = 1;
            if (std::abs(d.z) > std::abs(d[a])) a = 2;
            const int p = kP[a], q = kQ[a];
            const double kp = d[p] / d[a], kq = d[q] / d[a];
            // Slices: inside the non-zero box, between source and pixel, and where the in-slice
            // coordinates stay within the support [lo - 1, hi + 1].
            double lo = nz_lo_[a], hi = nz_hi_[a];
            lo = std::max(lo, std::min(o[a], o[a] + d[a]));
            hi = std::min(hi, std::max(o[a], o[a] + d[a]));
            for (int ax : {p, q}) {
                const double k = ax == p ? kp : kq;
                const double base = o[ax] - o[a] * k;  // coordinate at slice 0
                const double b0 = nz_lo_[ax] - 1.0, b1 = nz_hi_[ax] + 1.0;
                if (std::abs(k) < 1e-12) {
                    if (base < b0 || base > b1) hi = lo - 1.0;
                    continue;
                }
                double s_a = (b0 - base) / k, s_b = (b1 - base) / k;
                if (s_a > s_b) std::swap(s_a, s_b);
                lo = std::max(lo, s_a);
                hi = std::min(hi, s_b);
            }
            // A ray almost parallel to the slices' in-plane axis that misses has lo or hi far
            // beyond int range: reject it before converting.
            if (!(lo <= hi + 2e-6)) continue;
            const int s0 = int(std::ceil(lo - 1e-6)), s1 = int(std::floor(hi + 1e-6));
            if (s1 < s0) continue;
            const double dist_mm = glm::length(end_mm - view.source_mm);
            groups[a].push_back({float(o[p] - o[a] * kp + 1.0), float(kp), float(o[q] - o[a] * kq + 1.0), float(kq), s0, s1,
                                 r * view.cols + c, float(dist_mm / std::abs(d[a]))});
        }
    std::vector<float> acc(std::size_t(view.cols) * view.rows, 0.0f);
    for (int a = 0; a < 3; ++a) {
        const auto& g = groups[a];
        if (g.empty()) continue;
        const SliceStack& st = stacks_[a];
        const std::size_t np = std::size_t(st.np), slice_size = np * std::size_t(st.nq);
        // Blocks of neighbouring rays: their setups stay in L1 and the few slice rows they
        // cross stay in L2 while the block sweeps through all its slices.
        constexpr std::size_t kBlock = 512;
        for (std::size_t b0 = 0; b0 < g.size(); b0 += kBlock) {
            const std::size_t b1 = std::min(g.size(), b0 + kBlock);
            int s_min = g[b0].s0, s_max = g[b0].s1;
            for (std::size_t i = b0; i < b1; ++i) s_min = std::min(s_min, g[i].s0), s_max = std::max(s_max, g[i].s1);
            for (int sl = s_min; sl <= s_max; ++sl) {
                const float* slice = st.data.data() + std::size_t(sl) * slice_size;
                const float fs = float(sl);
                for (std::size_t i = b0; i < b1; ++i) {
                    const RaySetup& ray = g[i];
                    if (sl < ray.s0 || sl > ray.s1) continue;
                    // The slice range keeps u, w inside the padding (rounding of a few ulp
                    // stays inside the allocation too), so no clamping here.
                    const float u = ray.u0 + fs * ray.du;
                    const float w = ray.w0 + fs * ray.dw;
                    const int iu = int(u), iw = int(w);
                    const float fu = u - float(iu), fw = w - float(iw);
                    const float* px = slice + std::size_t(iw) * np + std::size_t(iu);
                    const float top = px[0] + fu * (px[1] - px[0]);
                    const float bot = px[np] + fu * (px[np + 1] - px[np]);
                    acc[ray.pixel] += top + fw * (bot - top);
                }
            }
        }
        for (const auto& ray : g) img.px[ray.pixel] = acc[ray.pixel] * ray.weight_mm;
    }
    return img;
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
