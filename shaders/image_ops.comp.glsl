#version 450
// Per-pixel image operations of tracking/image_ops.h and intensify.h (subtract_model), one
// invocation per output pixel; `precise` keeps the CPU's operation order (no fused multiply-add),
// so the results equal the CPU reference to the last float bit or nearly.
//  CROP_BILINEAR: out(i, j) = bilinear src at (x0 + i, y0 + j), edge pixels repeated.
//  DOWNSAMPLE2:   out(x, y) = 0.25 (sum of the 2x2 block at (2x, 2y)).
//  SUBTRACT_MODEL: out = a - (c0 + c1 b + c2 b² + c3 (x - cx) + c4 (y - cy)), in double.
layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, binding = 0) readonly buffer SrcA { float a_px[]; };
layout(std430, binding = 1) readonly buffer SrcB { float b_px[]; };
layout(std430, binding = 2) writeonly buffer Dst { float out_px[]; };
uniform ivec2 src_size;  // a's width, height
uniform ivec2 out_size;
uniform double x0, y0;
uniform double model[5];
uniform double centre_x, centre_y;

float a_at(int x, int y) { return a_px[y * src_size.x + x]; }

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= out_size.x || p.y >= out_size.y) return;
    int o = p.y * out_size.x + p.x;
#if defined(CROP_BILINEAR)
    int fx = int(floor(x0)), fy = int(floor(y0));
    precise double ax = x0 - double(fx), ay = y0 - double(fy);
    int x = fx + p.x, y = fy + p.y;
    int xa = clamp(x, 0, src_size.x - 1), xb = clamp(x + 1, 0, src_size.x - 1);
    int ya = clamp(y, 0, src_size.y - 1), yb = clamp(y + 1, 0, src_size.y - 1);
    precise double top = (1.0 - ax) * double(a_at(xa, ya)) + ax * double(a_at(xb, ya));
    precise double bot = (1.0 - ax) * double(a_at(xa, yb)) + ax * double(a_at(xb, yb));
    precise double v = (1.0 - ay) * top + ay * bot;
    out_px[o] = float(v);
#elif defined(DOWNSAMPLE2)
    precise float s = a_at(2 * p.x, 2 * p.y) + a_at(2 * p.x + 1, 2 * p.y);
    s = s + a_at(2 * p.x, 2 * p.y + 1);
    s = s + a_at(2 * p.x + 1, 2 * p.y + 1);
    precise float v = 0.25 * s;
    out_px[o] = v;
#elif defined(SUBTRACT_MODEL)
    double d = double(b_px[o]);
    precise double m = model[0] + model[1] * d + model[2] * d * d + model[3] * (double(p.x) - centre_x) +
                       model[4] * (double(p.y) - centre_y);
    precise double v = double(a_px[o]) - m;
    out_px[o] = float(v);
#else
#error "define CROP_BILINEAR, DOWNSAMPLE2 or SUBTRACT_MODEL"
#endif
}
