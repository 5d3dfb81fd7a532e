// Included by the DRR compute passes (no #version: see renderer/gl_program.cpp). One ROI
// pixel's ray in the volume's index space, from the view uniforms set by gl_drr.cpp's
// set_view_uniforms, and the exact clip of a segment to an axis-aligned box.
uniform vec3 src_i, p00_i, du_i, dv_i;  // index space: the source; ROI pixel (0, 0); steps per column / row
uniform vec3 rel00_w, du_w, dv_w;       // world mm: ROI pixel (0, 0) minus the source; steps per column / row

// The ray source -> centre of ROI pixel px is src_i + t d, t in [0, 1]; length_mm is its length.
void pixel_ray(ivec2 px, out vec3 d, out float length_mm) {
    d = (p00_i + float(px.x) * du_i + float(px.y) * dv_i) - src_i;
    length_mm = length(rel00_w + float(px.x) * du_w + float(px.y) * dv_w);
}

// Exact slab clip of a + t d, t in [0, 1], to the box lo <= p < hi: false when it misses.
bool clip_segment(vec3 a, vec3 d, vec3 lo, vec3 hi, out float t0, out float t1) {
    t0 = 0.0;
    t1 = 1.0;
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
    return hit && t1 > t0;
}
