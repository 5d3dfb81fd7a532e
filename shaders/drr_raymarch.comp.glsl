#version 450
// Trilinear ray march of one DRR ROI: the same rule as render_drr_cpu's Trilinear method
// (renderer/drr_cpu.h): index-space ray source -> pixel centre, clipped exactly to the box
// clip_lo..clip_hi (one voxel beyond the non-zero box, within the volume box), steps of
// step_mm from the entry point sampled at their midpoints, the partial last step sampled at
// its own midpoint and weighted by its true length; clamp-to-edge inside the volume.
layout(local_size_x = 16, local_size_y = 16) in;

#include "drr_volume.glsl"
#include "drr_ray.glsl"
layout(std430, binding = 1) writeonly buffer Out { float drr[]; };

uniform ivec2 roi_size;
uniform vec3 clip_lo, clip_hi;
uniform float step_mm;

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (px.x >= roi_size.x || px.y >= roi_size.y) return;
    vec3 a = src_i, d;
    float length_mm, t0, t1;
    pixel_ray(px, d, length_mm);
    float sum = 0.0;
    if (clip_segment(a, d, clip_lo, clip_hi, t0, t1)) {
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
