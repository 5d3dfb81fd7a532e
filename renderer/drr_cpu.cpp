// CPU reference DRR: Siddon/Jacobs exact path and trilinear ray march (conventions in the header
// and in renderer/drr.h).
#include "renderer/drr_cpu.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/errors.h"
#include "core/parallel.h"

namespace lt {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Everything a ray needs, computed once per render: no per-ray allocation.
struct Prepared {
    const float* mu = nullptr;
    int n[3] = {0, 0, 0};
    std::ptrdiff_t stride[3] = {1, 0, 0};
    int nz_min[3] = {0, 0, 0}, nz_max[3] = {-1, -1, -1};
    double exact_lo[3], exact_hi[3];  // index-space clip box of the exact method
    double tri_lo[3], tri_hi[3];      // ... and of the trilinear one
    double min_spacing_mm = 1.0;

    std::ptrdiff_t base = 0;  // index of the kept box's first voxel in grid strides (subtracted)
    const std::uint8_t* occupied = nullptr;  // MuVolume::block_occupied, or none: walk every voxel
    int blocks[3] = {0, 0, 0};

    explicit Prepared(const MuVolume& v) {
        mu = v.mu.voxels.data();
        for (int a = 0; a < 3; ++a) {
            n[a] = v.mu.grid.size[a];
            nz_min[a] = v.nz_min[a];
            nz_max[a] = v.nz_max[a];
            exact_lo[a] = nz_min[a] - 0.5;
            exact_hi[a] = nz_max[a] + 0.5;
        }
        const IndexBox tri = trilinear_clip_box(v.mu.grid.size, v.nz_min, v.nz_max);
        for (int a = 0; a < 3; ++a) {
            tri_lo[a] = tri.lo[a];
            tri_hi[a] = tri.hi[a];
        }
        const std::array<int, 3> kept = v.kept();
        stride[1] = kept[0];
        stride[2] = std::ptrdiff_t(kept[0]) * kept[1];
        base = v.kept_min[0] + v.kept_min[1] * stride[1] + v.kept_min[2] * stride[2];
        min_spacing_mm = lt::min_spacing_mm(v.mu.grid);
        if (!v.block_occupied.empty()) {
            occupied = v.block_occupied.data();
            for (int a = 0; a < 3; ++a) blocks[a] = v.blocks[a];
        }
    }
};

// Clips p(t) = a + t·d, t in [0, 1], to the half-open box [lo, hi). False: no overlap.
inline bool clip_to_box(const glm::dvec3& a, const glm::dvec3& d, const double* lo, const double* hi, double& t0,
                        double& t1) {
    t0 = 0.0;
    t1 = 1.0;
    for (int ax = 0; ax < 3; ++ax) {
        if (d[ax] == 0.0) {
            if (!(a[ax] >= lo[ax] && a[ax] < hi[ax])) return false;
            continue;
        }
        const double inv = 1.0 / d[ax];
        double ta = (lo[ax] - a[ax]) * inv, tb = (hi[ax] - a[ax]) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t1 > t0;
}

// Sum over voxels of mu · (Δt), for the part [t0, t1] of p(t) = a + t·d inside the non-zero box.
inline double traverse_exact(const Prepared& P, const glm::dvec3& a, const glm::dvec3& d, double t0, double t1) {
    double tnext[3], dt[3];
    std::ptrdiff_t step[3];
    int remaining[3];
    int i0[3];
    for (int ax = 0; ax < 3; ++ax) {
        const double p0 = a[ax] + t0 * d[ax], p1 = a[ax] + t1 * d[ax];
        int first, last;
        // Direction-aware rounding: a point on a boundary plane belongs to the voxel the ray
        // is moving into at entry, and to the one it leaves at exit.
        if (d[ax] > 0.0) {
            first = int(std::floor(p0 + 0.5));
            last = int(std::ceil(p1 + 0.5)) - 1;
        } else if (d[ax] < 0.0) {
            first = int(std::ceil(p0 + 0.5)) - 1;
            last = int(std::floor(p1 + 0.5));
        } else {
            first = last = int(std::floor(p0 + 0.5));
        }
        first = std::clamp(first, P.nz_min[ax], P.nz_max[ax]);
        last = std::clamp(last, P.nz_min[ax], P.nz_max[ax]);
        i0[ax] = first;
        remaining[ax] = std::abs(last - first);
        if (d[ax] > 0.0) {
            dt[ax] = 1.0 / d[ax];
            tnext[ax] = (first + 0.5 - a[ax]) * dt[ax];
            step[ax] = P.stride[ax];
        } else if (d[ax] < 0.0) {
            dt[ax] = -1.0 / d[ax];
            tnext[ax] = (a[ax] - (first - 0.5)) * dt[ax];
            step[ax] = -P.stride[ax];
        } else {
            dt[ax] = kInf;
            step[ax] = 0;
        }
        // An axis with no crossing left never wins the race below: the walk cannot leave
        // [first, last] on any axis, whatever the rounding.
        if (remaining[ax] == 0) tnext[ax] = kInf;
    }
    std::ptrdiff_t idx = i0[0] + i0[1] * P.stride[1] + i0[2] * P.stride[2] - P.base;
    // Walk cell by cell along the major axis (largest |d|: the others cross at most once
    // per major cell, so the common step is one predictable branch and no 3-way minimum).
    const int M = std::abs(d[0]) >= std::abs(d[1]) ? (std::abs(d[0]) >= std::abs(d[2]) ? 0 : 2)
                                                   : (std::abs(d[1]) >= std::abs(d[2]) ? 1 : 2);
    const int A = (M + 1) % 3, B = (M + 2) % 3;
    const int n_major = remaining[M];
    double tM = tnext[M];
    const double dtM = dt[M];
    const std::ptrdiff_t sM = step[M];
    double ta = tnext[A], tb = tnext[B];
    const double dta = dt[A], dtb = dt[B];
    const std::ptrdiff_t sa = step[A], sb = step[B];
    int rema = remaining[A], remb = remaining[B];
    const float* mu = P.mu;
    double t = t0, sum = 0.0;
    for (int s = 0; s <= n_major; ++s) {
        const double tend = s < n_major ? tM : t1;
        while (ta < tend || tb < tend) {
            if (ta <= tb) {
                sum += double(mu[idx]) * (ta - t);
                t = ta;
                idx += sa;
                ta = --rema == 0 ? kInf : ta + dta;
            } else {
                sum += double(mu[idx]) * (tb - t);
                t = tb;
                idx += sb;
                tb = --remb == 0 ? kInf : tb + dtb;
            }
        }
        sum += double(mu[idx]) * (tend - t);
        t = tend;
        if (s < n_major) idx += sM;
        tM += dtM;
    }
    return sum;
}

// traverse_exact over the runs of occupied blocks the segment [t0, t1] crosses (a block walk in
// the manner of Amanatides and Woo): the empty blocks between add exactly 0. The same sum as one
// walk but for the rounding of the restarted crossings (relative 1e-15).
inline double traverse_blocks(const Prepared& P, const glm::dvec3& a, const glm::dvec3& d, double t0, double t1) {
    constexpr int B = MuVolume::kBlockVox;
    int blk[3], stepb[3];
    double tnext[3], tdelta[3];
    for (int ax = 0; ax < 3; ++ax) {
        // Block b spans index space [b*B - 0.5, (b+1)*B - 0.5).
        const double q = (a[ax] + t0 * d[ax] + 0.5) / B;
        int b = d[ax] < 0.0 ? int(std::ceil(q)) - 1 : int(std::floor(q));
        b = std::clamp(b, 0, P.blocks[ax] - 1);
        blk[ax] = b;
        if (d[ax] > 0.0) {
            stepb[ax] = 1;
            tnext[ax] = ((b + 1) * double(B) - 0.5 - a[ax]) / d[ax];
            tdelta[ax] = B / d[ax];
        } else if (d[ax] < 0.0) {
            stepb[ax] = -1;
            tnext[ax] = (b * double(B) - 0.5 - a[ax]) / d[ax];
            tdelta[ax] = -B / d[ax];
        } else {
            stepb[ax] = 0;
            tnext[ax] = kInf;
            tdelta[ax] = kInf;
        }
    }
    const std::ptrdiff_t bstride[3] = {1, P.blocks[0], std::ptrdiff_t(P.blocks[0]) * P.blocks[1]};
    std::ptrdiff_t bi = blk[0] + blk[1] * bstride[1] + blk[2] * bstride[2];
    double sum = 0.0, t = t0, run_from = -1.0;
    bool in_run = false;
    // A run that is only a corner or an edge of a block (two or three block steps at one t, to
    // rounding) holds no length worth a float pixel (< 1e-12 of the segment); walked from a
    // point on several planes at once, its voxels can count as if entered (a full voxel, seen
    // at block corners), so it is left out.
    const double min_run = 1e-12 * (t1 - t0);
    for (;;) {
        if (P.occupied[bi]) {
            if (!in_run) run_from = t, in_run = true;
        } else if (in_run) {
            if (t - run_from > min_run) sum += traverse_exact(P, a, d, run_from, t);
            in_run = false;
        }
        const int ax = tnext[0] <= tnext[1] ? (tnext[0] <= tnext[2] ? 0 : 2) : (tnext[1] <= tnext[2] ? 1 : 2);
        if (!(tnext[ax] < t1)) break;
        t = tnext[ax];
        blk[ax] += stepb[ax];
        if (blk[ax] < 0 || blk[ax] >= P.blocks[ax]) break;
        bi += stepb[ax] * bstride[ax];
        tnext[ax] += tdelta[ax];
    }
    if (in_run && t1 - run_from > min_run) sum += traverse_exact(P, a, d, run_from, t1);
    return sum;
}

// Trilinear mu at index-space point x: clamp to edge inside the box (caller clips to it).
inline double sample_trilinear(const Prepared& P, double x, double y, double z) {
    const double q[3] = {x, y, z};
    int lo[3];
    std::ptrdiff_t hi_off[3];
    double f[3];
    for (int ax = 0; ax < 3; ++ax) {
        const int n = P.n[ax];
        const double c = std::clamp(q[ax], 0.0, double(n - 1));
        int i = int(c);  // c >= 0: truncation is floor
        if (i > n - 2) i = std::max(0, n - 2);
        lo[ax] = i;
        f[ax] = std::min(1.0, c - i);
        hi_off[ax] = n >= 2 ? P.stride[ax] : 0;
    }
    const float* b = P.mu + (lo[0] + lo[1] * P.stride[1] + lo[2] * P.stride[2] - P.base);
    const double c00 = b[0] + f[0] * (double(b[hi_off[0]]) - b[0]);
    const float* b1 = b + hi_off[1];
    const double c10 = b1[0] + f[0] * (double(b1[hi_off[0]]) - b1[0]);
    const float* b2 = b + hi_off[2];
    const double c01 = b2[0] + f[0] * (double(b2[hi_off[0]]) - b2[0]);
    const float* b3 = b2 + hi_off[1];
    const double c11 = b3[0] + f[0] * (double(b3[hi_off[0]]) - b3[0]);
    const double c0 = c00 + f[1] * (c10 - c00);
    const double c1 = c01 + f[1] * (c11 - c01);
    return c0 + f[2] * (c1 - c0);
}

// ∫ mu dl (mm) along p(t) = a + t·d, t in [t0, t1], the whole segment being length_mm long.
inline double march_trilinear(const Prepared& P, const glm::dvec3& a, const glm::dvec3& d, double t0, double t1,
                              double length_mm, double step_mm) {
    const double inside_mm = (t1 - t0) * length_mm;
    const double full = std::floor(inside_mm / step_mm);
    const long n_full = long(full);
    const double rest_mm = inside_mm - full * step_mm;
    const double dt = step_mm / length_mm;
    double sum = 0.0;
    for (long k = 0; k < n_full; ++k) {
        const double t = t0 + (double(k) + 0.5) * dt;
        sum += sample_trilinear(P, a.x + t * d.x, a.y + t * d.y, a.z + t * d.z);
    }
    sum *= step_mm;
    if (rest_mm > 0.0) {
        const double t = t0 + full * dt + 0.5 * rest_mm / length_mm;
        sum += rest_mm * sample_trilinear(P, a.x + t * d.x, a.y + t * d.y, a.z + t * d.z);
    }
    return sum;
}

double integrate(const Prepared& P, DrrMethod method, const glm::dvec3& a, const glm::dvec3& d, double length_mm,
                 double step_mm) {
    double t0, t1;
    if (method == DrrMethod::Exact) {
        if (!clip_to_box(a, d, P.exact_lo, P.exact_hi, t0, t1)) return 0.0;
        return (P.occupied ? traverse_blocks(P, a, d, t0, t1) : traverse_exact(P, a, d, t0, t1)) * length_mm;
    }
    if (!clip_to_box(a, d, P.tri_lo, P.tri_hi, t0, t1)) return 0.0;
    return march_trilinear(P, a, d, t0, t1, length_mm, step_mm);
}

double integrate_segment(const MuVolume& vol, const glm::dvec3& from_mm, const glm::dvec3& to_mm, DrrMethod method,
                         double step_vox) {
    if (!vol.built()) throw std::logic_error("DRR of an attenuation volume that was not built");
    if (vol.empty()) return 0.0;
    const Prepared P(vol);
    const glm::dvec3 a = vol.mu.grid.world_to_index(from_mm);
    const glm::dvec3 d = vol.mu.grid.world_to_index(to_mm) - a;
    const double length_mm = glm::length(to_mm - from_mm);
    if (!(length_mm > 0.0)) return 0.0;
    return integrate(P, method, a, d, length_mm, step_vox * P.min_spacing_mm);
}

}  // namespace

ImageF render_drr_cpu(const MuVolume& vol, const ViewGeometry& view, const DrrOptions& opts) {
    if (!vol.built()) throw std::logic_error("DRR of an attenuation volume that was not built");
    if (opts.method == DrrMethod::Slices)
        throw UsageError("the CPU DRR has no slices method: the two-directional slice rendering is a GL pass");
    check_source_outside(vol.mu.grid, view);
    const RectI roi = checked_drr_roi(view, opts.roi);
    if (opts.method == DrrMethod::Trilinear) check_drr_step(opts.step_vox);
    ImageF out(roi.w, roi.h, 0.0f);
    if (vol.empty() || roi.empty()) return out;

    const Prepared P(vol);
    const double step_mm = opts.step_vox * P.min_spacing_mm;
    const ViewInIndex v = view_in_index(vol.mu.grid, view, 0, 0);
    const glm::dvec3 src_w = view.source_mm;
    const glm::dvec3 &p00_w = v.p00_w, &du_w = v.du_w, &dv_w = v.dv_w;
    const glm::dvec3 &src_i = v.src_i, &p00_i = v.p00_i, &du_i = v.du_i, &dv_i = v.dv_i;

    // Tiles keep neighbouring rays (which read neighbouring voxels) on one thread.
    constexpr int kTileW = 32, kTileH = 8;
    const int tiles_x = (roi.w + kTileW - 1) / kTileW, tiles_y = (roi.h + kTileH - 1) / kTileH;
    parallel_for(
        tiles_x * tiles_y,
        [&](int begin, int end) {
            for (int tile = begin; tile < end; ++tile) {
                const int x0 = (tile % tiles_x) * kTileW, y0 = (tile / tiles_x) * kTileH;
                const int x1 = std::min(roi.w, x0 + kTileW), y1 = std::min(roi.h, y0 + kTileH);
                for (int y = y0; y < y1; ++y) {
                    const double r = roi.y + y;
                    for (int x = x0; x < x1; ++x) {
                        const double c = roi.x + x;
                        const glm::dvec3 end_w = p00_w + c * du_w + r * dv_w;
                        const glm::dvec3 end_i = p00_i + c * du_i + r * dv_i;
                        const double length_mm = glm::length(end_w - src_w);
                        out.at(x, y) = float(integrate(P, opts.method, src_i, end_i - src_i, length_mm, step_mm));
                    }
                }
            }
        },
        4, opts.threads);
    return out;
}

double integrate_ray_exact(const MuVolume& vol, const glm::dvec3& from_mm, const glm::dvec3& to_mm) {
    return integrate_segment(vol, from_mm, to_mm, DrrMethod::Exact, 1.0);
}

double integrate_ray_trilinear(const MuVolume& vol, const glm::dvec3& from_mm, const glm::dvec3& to_mm,
                               double step_vox) {
    check_drr_step(step_vox);
    return integrate_segment(vol, from_mm, to_mm, DrrMethod::Trilinear, step_vox);
}

}  // namespace lt
