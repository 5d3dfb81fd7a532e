#version 450
// Integral-length adjustment (paper, III.B): the blended sums are sums of mu at successive
// voxel planes; each is multiplied by the length of the ray between two successive planes
// of its set (mm per unit of i or j along this pixel's ray).
layout(local_size_x = 16, local_size_y = 16) in;
layout(binding = 0) uniform sampler2D sums_tex;  // .r: set x, .g: set y; texel (0,0) = ROI pixel (0,0)
layout(std430, binding = 1) writeonly buffer Out { float drr[]; };
uniform ivec2 roi_size;
#include "drr_ray.glsl"

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (px.x >= roi_size.x || px.y >= roi_size.y) return;
    vec3 d;
    float length_mm;
    pixel_ray(px, d, length_mm);
    vec3 per_mm = abs(d) / length_mm;  // index units per mm along the ray
    vec2 s = texelFetch(sums_tex, px, 0).rg;
    float v = 0.0;
    if (per_mm.x > 0.0) v += s.r / per_mm.x;
    if (per_mm.y > 0.0) v += s.g / per_mm.y;
    drr[px.y * roi_size.x + px.x] = v;
}
