#version 450
// Fragment (x, y) of the map: template row `row` times the target shifted by that row and the
// candidate's position, i.e. sum_s f'(s, row)·(w(x0 + x + s, y0 + y + row) - shift). The blend
// (GL_ONE, GL_ONE) into the r32f target adds the rows; ncc_map.comp.glsl (NUMERATOR_TEXTURE)
// turns the sum into CC. `shift` (the target's mean) keeps the float products small.
layout(std430, binding = 3) readonly buffer Templ { float tpl[]; };
layout(binding = 0) uniform sampler2D tgt;  // r32f target, raw values
uniform ivec2 psize;
uniform ivec2 cand_origin;
uniform float shift;
flat in int row;
layout(location = 0) out float num;
void main() {
    ivec2 m = ivec2(gl_FragCoord.xy);
    int x = cand_origin.x + m.x, y = cand_origin.y + m.y + row;
    float acc = 0.0;
    for (int u = 0; u < psize.x; ++u) acc += tpl[row * psize.x + u] * (texelFetch(tgt, ivec2(x + u, y), 0).r - shift);
    num = acc;
}
