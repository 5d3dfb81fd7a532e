#version 450
// Exact radiological path (Siddon/Jacobs as an incremental 3D DDA), the CPU Exact rule of
// renderer/drr_cpu.h: mu constant per voxel, the ray source -> pixel centre clipped exactly to
// the box of non-zero voxels, every voxel crossing visited, direction-aware rounding at entry
// and exit. Float arithmetic with positions relative to the entry point.
layout(local_size_x = 16, local_size_y = 16) in;

layout(binding = 0) uniform sampler3D mu_tex;  // sub-box of the volume starting at tex_origin
layout(std430, binding = 1) writeonly buffer Out { float drr[]; };

uniform ivec2 roi_size;
uniform vec3 src_i, p00_i, du_i, dv_i;  // index space; p00: ROI pixel (0, 0)
uniform vec3 rel00_w, du_w, dv_w;       // world mm
uniform ivec3 nz_min, nz_max;
uniform ivec3 tex_origin, tex_size;

const float kInf = 1.0 / 0.0;

float fetch(ivec3 v) { return texelFetch(mu_tex, clamp(v - tex_origin, ivec3(0), tex_size - 1), 0).r; }

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (px.x >= roi_size.x || px.y >= roi_size.y) return;
    vec3 a = src_i;
    vec3 d = (p00_i + float(px.x) * du_i + float(px.y) * dv_i) - src_i;
    float length_mm = length(rel00_w + float(px.x) * du_w + float(px.y) * dv_w);
    vec3 lo = vec3(nz_min) - 0.5, hi = vec3(nz_max) + 0.5;
    float t0 = 0.0, t1 = 1.0;
    bool hit = true;
    for (int ax = 0; ax < 3; ++ax) {
        if (d[ax] == 0.0) {
            if (!(a[ax] >= lo[ax] && a[ax] < hi[ax])) hit = false;
            continue;
        }
        float inv = 1.0 / d[ax];
        float ta = (lo[ax] - a[ax]) * inv, tb = (hi[ax] - a[ax]) * inv;
        t0 = max(t0, min(ta, tb));
        t1 = min(t1, max(ta, tb));
    }
    float sum = 0.0;
    if (hit && t1 > t0) {
        vec3 p0 = a + t0 * d, p1 = a + t1 * d;
        vec3 e = d / length_mm;             // index units per mm
        float L = (t1 - t0) * length_mm;    // mm inside the box
        ivec3 v, stp, remaining;
        vec3 tnext, dt;
        for (int ax = 0; ax < 3; ++ax) {
            int first, last;
            if (e[ax] > 0.0) {
                first = int(floor(p0[ax] + 0.5));
                last = int(ceil(p1[ax] + 0.5)) - 1;
            } else if (e[ax] < 0.0) {
                first = int(ceil(p0[ax] + 0.5)) - 1;
                last = int(floor(p1[ax] + 0.5));
            } else {
                first = last = int(floor(p0[ax] + 0.5));
            }
            first = clamp(first, nz_min[ax], nz_max[ax]);
            last = clamp(last, nz_min[ax], nz_max[ax]);
            v[ax] = first;
            remaining[ax] = abs(last - first);
            if (e[ax] > 0.0) {
                dt[ax] = 1.0 / e[ax];
                tnext[ax] = (float(first) + 0.5 - p0[ax]) * dt[ax];
                stp[ax] = 1;
            } else if (e[ax] < 0.0) {
                dt[ax] = -1.0 / e[ax];
                tnext[ax] = (p0[ax] - (float(first) - 0.5)) * dt[ax];
                stp[ax] = -1;
            } else {
                dt[ax] = kInf;
                tnext[ax] = kInf;
                stp[ax] = 0;
            }
            if (remaining[ax] == 0) tnext[ax] = kInf;
        }
        float t = 0.0;
        int cells = remaining.x + remaining.y + remaining.z + 1;
        for (int s = 0; s < cells; ++s) {
            int ax = tnext.x <= tnext.y ? (tnext.x <= tnext.z ? 0 : 2) : (tnext.y <= tnext.z ? 1 : 2);
            float tm = tnext[ax];
            if (!(tm < L)) {
                sum += fetch(v) * (L - t);
                break;
            }
            sum += fetch(v) * (tm - t);
            t = tm;
            v[ax] += stp[ax];
            remaining[ax] -= 1;
            tnext[ax] = remaining[ax] == 0 ? kInf : tm + dt[ax];
        }
    }
    drr[px.y * roi_size.x + px.x] = sum;
}
