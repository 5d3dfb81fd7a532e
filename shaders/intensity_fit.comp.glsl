#version 450
// Least-squares a·drr + b ≈ proj over the image minus the `exclude` box (tracking/intensify.h
// fit_intensity): two-pass sums in double in one workgroup; result {a, b, ok} stays on the GPU.
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Drr { float drr[]; };
layout(std430, binding = 1) readonly buffer Proj { float proj[]; };
layout(std430, binding = 2) writeonly buffer Fit { double fit[4]; };
uniform ivec2 size;
uniform ivec4 exclude;  // x, y, w, h; w <= 0: nothing excluded
shared double s0[256], s1[256], s2[256];

bool used(int i) {
    if (exclude.z <= 0 || exclude.w <= 0) return true;
    int x = i % size.x, y = i / size.x;
    return x < exclude.x || y < exclude.y || x >= exclude.x + exclude.z || y >= exclude.y + exclude.w;
}

void reduce3(int lid) {
    for (int s = 128; s > 0; s >>= 1) {
        if (lid < s) {
            s0[lid] += s0[lid + s];
            s1[lid] += s1[lid + s];
            s2[lid] += s2[lid + s];
        }
        barrier();
    }
}

void main() {
    int lid = int(gl_LocalInvocationID.x);
    int N = size.x * size.y;
    double n = 0.0, md = 0.0, mp = 0.0;
    for (int i = lid; i < N; i += 256)
        if (used(i)) {
            n += 1.0;
            md += double(drr[i]);
            mp += double(proj[i]);
        }
    s0[lid] = n;
    s1[lid] = md;
    s2[lid] = mp;
    barrier();
    reduce3(lid);
    n = s0[0];
    md = s1[0] / max(n, 1.0);
    mp = s2[0] / max(n, 1.0);
    barrier();
    double sdd = 0.0, sdp = 0.0;
    for (int i = lid; i < N; i += 256)
        if (used(i)) {
            double d = double(drr[i]) - md;
            sdd += d * d;
            sdp += d * (double(proj[i]) - mp);
        }
    s0[lid] = sdd;
    s1[lid] = sdp;
    s2[lid] = 0.0;
    barrier();
    reduce3(lid);
    if (lid == 0) {
        double a = 0.0, b = 0.0, ok = 0.0;
        if (n >= 3.0) {
            b = mp;
            if (s0[0] > 1e-14 * n * max(1.0, md * md)) {
                a = s1[0] / s0[0];
                b = mp - a * md;
                ok = 1.0;
            }
        }
        fit[0] = a;
        fit[1] = b;
        fit[2] = ok;
        fit[3] = n;
    }
}
