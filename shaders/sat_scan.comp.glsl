#version 450
// The summed-area tables of sat_build.comp.glsl (same layout, same double sums of v - shift)
// built by a parallel scan: one workgroup per row (phase 0) or column (phase 1). Each of the
// 256 invocations sums its contiguous chunk serially, the 256 partial sums are scanned in
// shared memory by recursive doubling (Hillis-Steele, the paper's scheme), and each chunk is
// rewritten with its exclusive prefix: O(n) work, O(n/256 + log 256) steps per line.
// Double throughout, so the 16-bit-offset case keeps the serial build's precision (only the
// order of the additions differs).
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Src { float img[]; };
layout(std430, binding = 1) buffer Sum1 { double s1[]; };
layout(std430, binding = 2) buffer Sum2 { double s2[]; };
uniform ivec2 size;  // image width, height
uniform int phase;
uniform double shift;

const int N = 256;
shared double pa[N], pb[N];

int W1() { return size.x + 1; }
// Element k of the line: row `line` (phase 0: pixel k of image row line-1, as v and v^2) or
// column `line` (phase 1: SAT row k+1, the row sums).
void element(int line, int k, out double a, out double b) {
    if (phase == 0) {
        double v = double(img[(line - 1) * size.x + k]) - shift;
        a = v;
        b = v * v;
    } else {
        a = s1[(k + 1) * W1() + line];
        b = s2[(k + 1) * W1() + line];
    }
}
int cell(int line, int k) { return phase == 0 ? line * W1() + k + 1 : (k + 1) * W1() + line; }

void main() {
    int line = int(gl_WorkGroupID.x), lid = int(gl_LocalInvocationID.x);
    int L = phase == 0 ? size.x : size.y;
    if (phase == 0) {
        if (line == 0) {
            for (int x = lid; x <= size.x; x += N) {
                s1[x] = 0.0;
                s2[x] = 0.0;
            }
            return;
        }
        if (lid == 0) {
            s1[line * W1()] = 0.0;
            s2[line * W1()] = 0.0;
        }
    }
    int chunk = (L + N - 1) / N, b0 = lid * chunk, e0 = min(L, b0 + chunk);
    double a = 0.0, b = 0.0, ea, eb;
    for (int k = b0; k < e0; ++k) {
        element(line, k, ea, eb);
        a += ea;
        b += eb;
    }
    pa[lid] = a;
    pb[lid] = b;
    barrier();
    for (int off = 1; off < N; off <<= 1) {
        double ta = lid >= off ? pa[lid - off] : 0.0, tb = lid >= off ? pb[lid - off] : 0.0;
        barrier();
        pa[lid] += ta;
        pb[lid] += tb;
        barrier();
    }
    a = lid > 0 ? pa[lid - 1] : 0.0;
    b = lid > 0 ? pb[lid - 1] : 0.0;
    for (int k = b0; k < e0; ++k) {
        element(line, k, ea, eb);
        a += ea;
        b += eb;
        s1[cell(line, k)] = a;
        s2[cell(line, k)] = b;
    }
}
