#version 450
// Summed-area tables (paper, section V) of v - shift and (v - shift)^2, (W+1) x (H+1) with a
// zero first row and column. Phase 0 scans each row, phase 1 each column; one invocation per
// strip. Sequential scans in double (core since GLSL 4.00) on data shifted by the image's own
// mean keep the 16-bit-offset case exact; NAIVE_F32 builds the textbook float32 table of the
// raw values, only to show in a test why we do not use it.
layout(local_size_x = 64) in;
#ifdef NAIVE_F32
#define REAL float
#else
#define REAL double
#endif
layout(std430, binding = 0) readonly buffer Src { float img[]; };
layout(std430, binding = 1) buffer Sum1 { REAL s1[]; };
layout(std430, binding = 2) buffer Sum2 { REAL s2[]; };
uniform ivec2 size;  // image width, height
uniform int phase;
uniform double shift;

void main() {
    int id = int(gl_GlobalInvocationID.x);
    int W = size.x, H = size.y, W1 = size.x + 1;
    if (phase == 0) {
        if (id > H) return;
        if (id == 0) {
            for (int x = 0; x <= W; ++x) {
                s1[x] = REAL(0);
                s2[x] = REAL(0);
            }
            return;
        }
        int y = id - 1;
        REAL a = REAL(0), b = REAL(0);
        s1[id * W1] = REAL(0);
        s2[id * W1] = REAL(0);
#ifdef NAIVE_F32
        REAL sh = REAL(0);
#else
        REAL sh = REAL(shift);
#endif
        for (int x = 0; x < W; ++x) {
            REAL v = REAL(img[y * W + x]) - sh;
            a += v;
            b += v * v;
            s1[id * W1 + x + 1] = a;
            s2[id * W1 + x + 1] = b;
        }
    } else {
        if (id > W) return;
        REAL a = REAL(0), b = REAL(0);
        for (int y = 1; y <= H; ++y) {
            a += s1[y * W1 + id];
            b += s2[y * W1 + id];
            s1[y * W1 + id] = a;
            s2[y * W1 + id] = b;
        }
    }
}
