#version 450
// In-place radix-2 FFT (decimation in time) of complex double lines: one workgroup per line of
// n = 2^log2n elements (n <= 2048: the line lives in 32 KiB of shared memory), bit-reversed load,
// log2n butterfly stages. Rows: stride 1; columns: stride = row length. Twiddles exp(-2 pi i j / n)
// come from the CPU in double (GLSL has no double sin/cos). `inverse` conjugates them; the
// 1/(P Q) scale is applied by the consumer.
layout(local_size_x = 256) in;
layout(std430, binding = 0) buffer Data { dvec2 d[]; };
layout(std430, binding = 1) readonly buffer Twiddle { dvec2 tw[]; };
uniform int log2n;
uniform int stride;       // between elements of a line
uniform int line_stride;  // between lines
uniform int inverse;

shared dvec2 buf[2048];

void main() {
    int n = 1 << log2n, line = int(gl_WorkGroupID.x), lid = int(gl_LocalInvocationID.x);
    int base = line * line_stride;
    for (int i = lid; i < n; i += 256) {
        int r = log2n == 0 ? 0 : int(bitfieldReverse(uint(i)) >> uint(32 - log2n));
        buf[r] = d[base + i * stride];
    }
    barrier();
    for (int len = 2; len <= n; len <<= 1) {
        int half_len = len >> 1, step = n / len;
        for (int k = lid; k < n / 2; k += 256) {
            int j = k % half_len, i0 = (k / half_len) * len + j, i1 = i0 + half_len;
            dvec2 w = tw[j * step];
            if (inverse != 0) w.y = -w.y;
            dvec2 a = buf[i0], b = buf[i1];
            dvec2 t = dvec2(w.x * b.x - w.y * b.y, w.x * b.y + w.y * b.x);
            buf[i0] = a + t;
            buf[i1] = a - t;
        }
        barrier();
    }
    for (int i = lid; i < n; i += 256) d[base + i * stride] = buf[i];
}
