#version 450
// The reductions of tracking/image_ops.h and intensify.h in one workgroup, in double: each
// invocation sums a strided share of the pixels, then a tree over shared memory. Only the sums
// come back to the host (a few doubles), where tracker.cpp gives them their meaning.
//  CENTROID:  sum v, sum v·x, sum v·y of image a.
//  STRUCTURE: forward-difference structure tensor sums of a inside `rect` (clipped), and n.
//  INTENSITY_STATS, then INTENSITY: intensity_sums(drr = a, proj = b, exclude): n, mean, sd,
//             flat, then A (5x5), B (5). The second dispatch reads the first's result (binding 4):
//             a total reduced in shared memory is valid in invocation 0 only (on llvmpipe the
//             other SIMD groups read a stale value after barrier()), so totals that every
//             invocation needs go through a buffer between dispatches.
//  ALIGNMENT: alignment_sums(big = a, drr = b, model, exclude): hxx, hxy, hyy, bx, by.
//  ZERO_MEAN: the NCC template f' = float(a - mean) into out_px, mean = stats[0] / n (a CENTROID
//             sum); back come the mean, sum (a - mean)² (exact, for the flat test), and the sum
//             and squared norm of the float values f' the map will use.
layout(local_size_x = 128) in;
layout(std430, binding = 0) readonly buffer SrcA { float a_px[]; };
layout(std430, binding = 1) readonly buffer SrcB { float b_px[]; };
layout(std430, binding = 2) writeonly buffer Dst { float out_px[]; };
layout(std430, binding = 3) writeonly buffer Result { double result[]; };
layout(std430, binding = 4) readonly buffer Stats { double stats[]; };
uniform ivec2 a_size;
uniform ivec2 b_size;
uniform ivec4 rect;     // STRUCTURE: x, y, w, h
uniform ivec4 exclude;  // x, y, w, h; empty (w or h <= 0): nothing excluded
uniform double model[5];
uniform double centre_x, centre_y;
uniform int phase;

shared double red[128];
// Not a global variable: llvmpipe does not keep private globals across barrier().
#define lid int(gl_LocalInvocationID.x)

// Sum of v over the workgroup (every invocation must call it, in the same order).
double reduce_sum(double v) {
    red[lid] = v;
    barrier();
    for (int s = 64; s > 0; s >>= 1) {
        if (lid < s) red[lid] += red[lid + s];
            barrier();
    }
    double r = red[0];
    barrier();
    return r;
}

bool excluded(int x, int y) {
    return exclude.z > 0 && exclude.w > 0 && x >= exclude.x && y >= exclude.y && x < exclude.x + exclude.z &&
           y < exclude.y + exclude.w;
}

float a_at(int x, int y) { return a_px[y * a_size.x + x]; }
float b_at(int x, int y) { return b_px[y * b_size.x + x]; }

void main() {
#if defined(CENTROID)
    int N = a_size.x * a_size.y;
    double s = 0.0, sx = 0.0, sy = 0.0;
    for (int i = lid; i < N; i += 128) {
        double v = double(a_px[i]);
        s += v;
        sx += v * double(i % a_size.x);
        sy += v * double(i / a_size.x);
    }
    s = reduce_sum(s);
    sx = reduce_sum(sx);
    sy = reduce_sum(sy);
    if (lid == 0) {
        result[0] = s;
        result[1] = sx;
        result[2] = sy;
    }
#elif defined(STRUCTURE)
    int qx0 = max(rect.x, 0), qy0 = max(rect.y, 0);
    int qx1 = min(rect.x + rect.z, a_size.x), qy1 = min(rect.y + rect.w, a_size.y);
    int w = qx1 - 1 - qx0, h = qy1 - 1 - qy0;  // pixels with right and lower neighbours inside
    double sxx = 0.0, sxy = 0.0, syy = 0.0, n = 0.0;
    if (w > 0 && h > 0)
        for (int i = lid; i < w * h; i += 128) {
            int x = qx0 + i % w, y = qy0 + i / w;
            double v = double(a_at(x, y));
            double gx = double(a_at(x + 1, y)) - v, gy = double(a_at(x, y + 1)) - v;
            sxx += gx * gx;
            sxy += gx * gy;
            syy += gy * gy;
            n += 1.0;
        }
    sxx = reduce_sum(sxx);
    sxy = reduce_sum(sxy);
    syy = reduce_sum(syy);
    n = reduce_sum(n);
    if (lid == 0) {
        result[0] = sxx;
        result[1] = sxy;
        result[2] = syy;
        result[3] = n;
    }
#elif defined(INTENSITY_STATS)
    // Two dispatches of this variant: PHASE 0 sums n, drr and proj; PHASE 1 reads the mean and
    // sums the squared deviations, then writes n, mean, sd, flat, sum proj.
    int W = a_size.x, N = a_size.x * a_size.y;
    if (phase == 0) {
        double n = 0.0, sd_ = 0.0, sp = 0.0;
        for (int i = lid; i < N; i += 128)
            if (!excluded(i % W, i / W)) {
                n += 1.0;
                sd_ += double(a_px[i]);
                sp += double(b_px[i]);
            }
        n = reduce_sum(n);
        sd_ = reduce_sum(sd_);
        sp = reduce_sum(sp);
        if (lid == 0) {
            result[0] = n;
            result[1] = n > 0.0 ? sd_ / n : 0.0;
            result[4] = sp;
        }
    } else {
        double n = stats[0], mean = stats[1];
        double sq = 0.0;
        for (int i = lid; i < N; i += 128)
            if (!excluded(i % W, i / W)) {
                double d = double(a_px[i]) - mean;
                sq += d * d;
            }
        sq = reduce_sum(sq);
        if (lid == 0) {
            double sd = n > 0.0 ? sqrt(sq / n) : 0.0;
            result[0] = n;
            result[1] = mean;
            result[2] = sd;
            result[3] = (!(n > 0.0) || !(sd > 1e-12 * max(1.0, abs(mean)))) ? 1.0 : 0.0;  // = intensity_sums
            result[4] = stats[4];
        }
    }
#elif defined(INTENSITY)
    // stats: n, mean, sd, flat (from INTENSITY_STATS); only run when not flat.
    int W = a_size.x, N = a_size.x * a_size.y;
    double mean = stats[1], sd = stats[2];
    double cx = 0.5 * double(a_size.x - 1), cy = 0.5 * double(a_size.y - 1);
    double acc[20];  // A's upper triangle (15), then B (5)
    for (int k = 0; k < 20; ++k) acc[k] = 0.0;
    for (int i = lid; i < N; i += 128) {
        int x = i % W, y = i / W;
        if (excluded(x, y)) continue;
        double t = (double(a_px[i]) - mean) / sd;
        double f[5] = double[5](1.0, t, t * t, (double(x) - cx) / double(a_size.x), (double(y) - cy) / double(a_size.y));
        double p = double(b_px[i]);
        int k = 0;
        for (int r = 0; r < 5; ++r)
            for (int c = r; c < 5; ++c) acc[k++] += f[r] * f[c];
        for (int r = 0; r < 5; ++r) acc[15 + r] += f[r] * p;
    }
    for (int k = 0; k < 20; ++k) acc[k] = reduce_sum(acc[k]);
    if (lid == 0)
        for (int k = 0; k < 20; ++k) result[k] = acc[k];
#elif defined(ALIGNMENT)
    int w = b_size.x, h = b_size.y;
    double hxx = 0.0, hxy = 0.0, hyy = 0.0, bx = 0.0, by = 0.0;
    for (int i = lid; i < w * h; i += 128) {
        int x = i % w, y = i / w;
        if (excluded(x, y)) continue;
        double d = double(b_at(x, y));
        double m = model[0] + model[1] * d + model[2] * d * d + model[3] * (double(x) - centre_x) +
                   model[4] * (double(y) - centre_y);
        double r = double(a_at(x + 1, y + 1)) - m;
        double gx = 0.5 * (double(a_at(x + 2, y + 1)) - double(a_at(x, y + 1)));
        double gy = 0.5 * (double(a_at(x + 1, y + 2)) - double(a_at(x + 1, y)));
        hxx += gx * gx;
        hxy += gx * gy;
        hyy += gy * gy;
        bx += gx * r;
        by += gy * r;
    }
    hxx = reduce_sum(hxx);
    hxy = reduce_sum(hxy);
    hyy = reduce_sum(hyy);
    bx = reduce_sum(bx);
    by = reduce_sum(by);
    if (lid == 0) {
        result[0] = hxx;
        result[1] = hxy;
        result[2] = hyy;
        result[3] = bx;
        result[4] = by;
    }
#elif defined(ZERO_MEAN)
    int N = a_size.x * a_size.y;
    double mean = stats[0] / double(N);
    double a2_exact = 0.0, fsum = 0.0, a2 = 0.0;
    for (int i = lid; i < N; i += 128) {
        double d = double(a_px[i]) - mean;
        float z = float(d);
        out_px[i] = z;
        a2_exact += d * d;
        fsum += double(z);
        a2 += double(z) * double(z);
    }
    a2_exact = reduce_sum(a2_exact);
    fsum = reduce_sum(fsum);
    a2 = reduce_sum(a2);
    if (lid == 0) {
        result[0] = mean;
        result[1] = a2_exact;
        result[2] = fsum;
        result[3] = a2;
    }
#else
#error "define CENTROID, STRUCTURE, INTENSITY_STATS, INTENSITY, ALIGNMENT or ZERO_MEAN"
#endif
}
