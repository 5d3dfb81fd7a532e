#version 450
// Samples mu on the voxel plane (bilinear within the plane: the plane coordinate is a voxel
// centre) and splits the cone between the two quad sets. The default split is the clipping
// plane through the source where a ray crosses i-planes and j-planes equally often
// (|d_i| = |d_j| in index space): each pixel's ray is drawn by exactly one set, the one whose
// planes it crosses most often, so the spacing along the ray never exceeds sqrt(2) voxels.
// split_at_edge selects the paper's plane through a volume edge instead. Either way the
// choice is made per pixel from its ray, identically for both sets.
// Set x goes to .r, set y to .g: the adjustment pass scales each by its own segment length.
#include "drr_volume.glsl"
uniform ivec2 roi_origin;
uniform vec3 src_i, p00_i, du_i, dv_i;  // detector pixel (0, 0) here, not the ROI's
uniform int split_at_edge;              // 1: the paper's plane through the source and a volume edge

in vec3 p_index;
flat in int plane_axis;
flat in float plane_coord;
layout(location = 0) out vec2 sums;

void main() {
    vec2 pixel = vec2(roi_origin) + floor(gl_FragCoord.xy);
    vec3 d = p00_i + pixel.x * du_i + pixel.y * dv_i - src_i;
    bool set_x = abs(d.x) >= abs(d.y);
    if (split_at_edge != 0) {
        // The paper's rule: the plane through the source and the vertical volume edge between
        // the two faces it sees; rays entering through an i-face take the i-planes, rays
        // entering through a j-face the j-planes (the face whose slab is entered last).
        vec3 lo = vec3(tex_origin) - 0.5, hi = vec3(tex_origin + tex_size) - 0.5;
        vec2 t_in = vec2(-1.0 / 0.0);
        for (int a = 0; a < 2; ++a)
            if (d[a] != 0.0) t_in[a] = min((lo[a] - src_i[a]) / d[a], (hi[a] - src_i[a]) / d[a]);
        set_x = t_in.x >= t_in.y;
    }
    if (set_x != (plane_axis == 0)) discard;
    vec3 q = p_index;
    q[plane_axis] = plane_coord;
    float mu = sample_trilinear(q);  // with the plane coordinate exact: bilinear within the plane
    sums = plane_axis == 0 ? vec2(mu, 0.0) : vec2(0.0, mu);
}
