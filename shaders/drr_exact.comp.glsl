#version 450
// Exact radiological path (Siddon/Jacobs as an incremental 3D DDA), the CPU Exact rule of
// renderer/drr_cpu.h: mu constant per voxel, the ray source -> pixel centre clipped exactly to
// the box of non-zero voxels, every voxel crossing visited, direction-aware rounding at entry
// and exit. Float arithmetic with positions relative to the entry point.
layout(local_size_x = 16, local_size_y = 16) in;

#include "drr_volume.glsl"
#include "drr_ray.glsl"
layout(std430, binding = 1) writeonly buffer Out { float drr[]; };

uniform ivec2 roi_size;
uniform ivec3 nz_min, nz_max;

const float kInf = 1.0 / 0.0;

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (px.x >= roi_size.x || px.y >= roi_size.y) return;
    vec3 a = src_i, d;
    float length_mm, t0, t1;
    pixel_ray(px, d, length_mm);
    float sum = 0.0;
    if (clip_segment(a, d, vec3(nz_min) - 0.5, vec3(nz_max) + 0.5, t0, t1)) {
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
