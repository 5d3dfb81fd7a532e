#version 450
// Element-wise passes of the FFT NCC numerator on P x Q complex double grids:
//  - PACK: src (w x h floats) minus `shift`, zero-padded, as real parts;
//  - default: spec = other · conj(spec), the spectrum of the cross-correlation
//    sum_s,t f(s,t)·w(x+s, y+t) (other = target spectrum, spec = template spectrum).
layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, binding = 0) readonly buffer Src { float src[]; };
layout(std430, binding = 1) buffer Spec { dvec2 spec[]; };
layout(std430, binding = 2) readonly buffer Other { dvec2 other[]; };
uniform ivec2 src_size;
uniform ivec2 padded;
uniform double shift;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= padded.x || p.y >= padded.y) return;
    int i = p.y * padded.x + p.x;
#ifdef PACK
    bool in_src = p.x < src_size.x && p.y < src_size.y;
    spec[i] = dvec2(in_src ? double(src[p.y * src_size.x + p.x]) - shift : 0.0, 0.0);
#else
    dvec2 a = other[i], c = spec[i];
    spec[i] = dvec2(a.x * c.x + a.y * c.y, a.y * c.x - a.x * c.y);
#endif
}
