#version 450
// Trilinear ray march of one DRR ROI: the same rule as render_drr_cpu's Trilinear method
// (renderer/drr_cpu.h): index-space ray source -> pixel centre, clipped exactly to the box
// clip_lo..clip_hi (one voxel beyond the non-zero box, within the volume box), steps of
// step_mm from the entry point sampled at their midpoints, the partial last step sampled at
// its own midpoint and weighted by its true length; clamp-to-edge inside the volume.
layout(local_size_x = 16, local_size_y = 16) in;

layout(binding = 0) uniform sampler3D mu_tex;  // sub-box of the volume starting at tex_origin
layout(std430, binding = 1) writeonly buffer Out { float drr[]; };

uniform ivec2 roi_size;
uniform vec3 src_i;        // source, index space
uniform vec3 p00_i;        // centre of ROI pixel (0, 0), index space
uniform vec3 du_i, dv_i;   // index-space step per column / row
uniform vec3 rel00_w;      // ROI pixel (0, 0) minus source, world mm
uniform vec3 du_w, dv_w;   // world step per column / row
uniform vec3 clip_lo, clip_hi;
uniform ivec3 vol_size;    // full volume, voxels
uniform ivec3 tex_origin;  // volume index of texel (0, 0, 0)
uniform ivec3 tex_size;
uniform float step_mm;

float fetch(ivec3 v) {
    return texelFetch(mu_tex, clamp(v - tex_origin, ivec3(0), tex_size - 1), 0).r;
}

float sample_trilinear(vec3 q) {
    ivec3 lo;
    vec3 f;
    ivec3 hi_off;
    for (int a = 0; a < 3; ++a) {
        float c = clamp(q[a], 0.0, float(vol_size[a] - 1));
        int i = int(c);
        if (i > vol_size[a] - 2) i = max(0, vol_size[a] - 2);
        lo[a] = i;
        f[a] = min(1.0, c - float(i));
        hi_off[a] = vol_size[a] >= 2 ? 1 : 0;
    }
    float c000 = fetch(lo), c100 = fetch(lo + ivec3(hi_off.x, 0, 0));
    float c010 = fetch(lo + ivec3(0, hi_off.y, 0)), c110 = fetch(lo + ivec3(hi_off.x, hi_off.y, 0));
    float c001 = fetch(lo + ivec3(0, 0, hi_off.z)), c101 = fetch(lo + ivec3(hi_off.x, 0, hi_off.z));
    float c011 = fetch(lo + ivec3(0, hi_off.y, hi_off.z)), c111 = fetch(lo + hi_off);
    float c00 = c000 + f.x * (c100 - c000), c10 = c010 + f.x * (c110 - c010);
    float c01 = c001 + f.x * (c101 - c001), c11 = c011 + f.x * (c111 - c011);
    float c0 = c00 + f.y * (c10 - c00), c1 = c01 + f.y * (c11 - c01);
    return c0 + f.z * (c1 - c0);
}

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (px.x >= roi_size.x || px.y >= roi_size.y) return;
    vec3 a = src_i;
    vec3 d = (p00_i + float(px.x) * du_i + float(px.y) * dv_i) - src_i;
    float length_mm = length(rel00_w + float(px.x) * du_w + float(px.y) * dv_w);
    // Exact slab clip of p(t) = a + t d, t in [0, 1].
    float t0 = 0.0, t1 = 1.0;
    bool hit = true;
    for (int ax = 0; ax < 3; ++ax) {
        if (d[ax] == 0.0) {
            if (!(a[ax] >= clip_lo[ax] && a[ax] < clip_hi[ax])) hit = false;
            continue;
        }
        float inv = 1.0 / d[ax];
        float ta = (clip_lo[ax] - a[ax]) * inv, tb = (clip_hi[ax] - a[ax]) * inv;
        t0 = max(t0, min(ta, tb));
        t1 = min(t1, max(ta, tb));
    }
    float sum = 0.0;
    if (hit && t1 > t0) {
        // Positions relative to the entry point keep float precision near the volume.
        vec3 entry = a + t0 * d;
        vec3 dir = d / length_mm;  // index-space change per mm
        float inside_mm = (t1 - t0) * length_mm;
        float full = floor(inside_mm / step_mm);
        int n_full = int(full);
        float rest_mm = inside_mm - full * step_mm;
        float acc = 0.0;
        for (int k = 0; k < n_full; ++k) acc += sample_trilinear(entry + ((float(k) + 0.5) * step_mm) * dir);
        sum = acc * step_mm;
        if (rest_mm > 0.0) sum += rest_mm * sample_trilinear(entry + (full * step_mm + 0.5 * rest_mm) * dir);
    }
    drr[px.y * roi_size.x + px.x] = sum;
}
