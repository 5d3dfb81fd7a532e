#version 450
// Diagnostic: standard deviation of every tw x th window from the summed-area tables
// (double tables of shifted data, or NAIVE_F32 float tables of raw data evaluated in float).
layout(local_size_x = 16, local_size_y = 16) in;
#ifdef NAIVE_F32
#define REAL float
#else
#define REAL double
#endif
layout(std430, binding = 1) readonly buffer Sum1 { REAL s1[]; };
layout(std430, binding = 2) readonly buffer Sum2 { REAL s2[]; };
layout(std430, binding = 3) writeonly buffer Out { double std_out[]; };
uniform ivec2 size;   // image
uniform ivec2 win;    // window
uniform ivec2 count;  // positions

REAL box1(int x, int y) {
    int W1 = size.x + 1;
    return s1[(y + win.y) * W1 + x + win.x] - s1[y * W1 + x + win.x] - s1[(y + win.y) * W1 + x] + s1[y * W1 + x];
}
REAL box2(int x, int y) {
    int W1 = size.x + 1;
    return s2[(y + win.y) * W1 + x + win.x] - s2[y * W1 + x + win.x] - s2[(y + win.y) * W1 + x] + s2[y * W1 + x];
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= count.x || p.y >= count.y) return;
    REAL n = REAL(win.x * win.y);
    REAL a = box1(p.x, p.y), b = box2(p.x, p.y);
    REAL var = max(REAL(0), (b - a * a / n) / n);
    std_out[p.y * count.x + p.x] = double(sqrt(var));
}
