// Included by the DRR passes (no #version: see renderer/gl_program.cpp). The attenuation
// volume on the GPU (gl_drr.h GlVolume: the texture holds a sub-box starting at tex_origin)
// and its clamp-to-edge trilinear interpolant, the rule of renderer/drr_cpu.h.
layout(binding = 0) uniform sampler3D mu_tex;
uniform ivec3 vol_size;    // full volume, voxels
uniform ivec3 tex_origin;  // volume index of texel (0, 0, 0)
uniform ivec3 tex_size;

float fetch(ivec3 v) { return texelFetch(mu_tex, clamp(v - tex_origin, ivec3(0), tex_size - 1), 0).r; }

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
