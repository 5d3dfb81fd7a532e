#version 450
// Peak of an NCC map on the GPU, the rules of tracking/ncc.cpp find_peak: best non-flat
// position (first in row-major order on ties), sub-pixel offset from a least-squares 2D
// quadratic over its 3x3 neighbourhood (when complete, concave and its vertex within 1 px),
// else separable 3-point parabolas (clamped to +-0.5; 0 where a neighbour is missing), and the best local maximum farther than exclusion_px (-1 if none). One workgroup;
// eight numbers come back.
layout(local_size_x = 256) in;
layout(std430, binding = 4) readonly buffer Map { float cc[]; };
layout(std430, binding = 5) readonly buffer Flat { uint flat_flag[]; };
layout(std430, binding = 6) writeonly buffer Result { double res[8]; };  // valid, x, y, cc, dx, dy, second, its index
uniform ivec2 msize;
uniform double exclusion_px;

shared float sv[256];
shared int si[256];

bool usable(int x, int y) {
    return x >= 0 && y >= 0 && x < msize.x && y < msize.y && flat_flag[y * msize.x + x] == 0u;
}
double vertex_offset(double l, double c, double r) {
    double d = l - 2.0 * c + r;
    if (!(d < 0.0)) return 0.0;
    return clamp(0.5 * (l - r) / d, -0.5, 0.5);
}

// Each invocation has put a value and its map index (-1: none) in sv, si: leaves the largest in
// sv[0], si[0], on a tie the first in raster order (as tracking/ncc.cpp).
void reduce_argmax(int lid) {
    barrier();
    for (int s = 128; s > 0; s >>= 1) {
        if (lid < s) {
            float v = sv[lid + s];
            int j = si[lid + s];
            if (j >= 0 && (si[lid] < 0 || v > sv[lid] || (v == sv[lid] && j < si[lid]))) {
                sv[lid] = v;
                si[lid] = j;
            }
        }
        barrier();
    }
}

void main() {
    int lid = int(gl_LocalInvocationID.x);
    int N = msize.x * msize.y;
    float best = -2.0;
    int bi = -1;
    for (int i = lid; i < N; i += 256)
        if (flat_flag[i] == 0u && cc[i] > best) {
            best = cc[i];
            bi = i;
        }
    sv[lid] = best;
    si[lid] = bi;
    reduce_argmax(lid);
    int peak = si[0];
    float peak_cc = sv[0];
    barrier();
    if (peak < 0) {
        if (lid == 0) {
            res[0] = 0.0;
            res[6] = -1.0;
        }
        return;
    }
    int bx = peak % msize.x, by = peak / msize.x;
    double ex2 = exclusion_px * exclusion_px;
    float second = -1.0;
    int second_i = -1;
    for (int i = lid; i < N; i += 256) {
        if (flat_flag[i] != 0u) continue;
        float v = cc[i];
        if (v <= second) continue;
        int x = i % msize.x, y = i / msize.x;
        double ddx = double(x - bx), ddy = double(y - by);
        if (ddx * ddx + ddy * ddy <= ex2) continue;
        bool local_max = true;
        for (int j = -1; j <= 1; ++j)
            for (int k = -1; k <= 1; ++k)
                if ((j != 0 || k != 0) && usable(x + k, y + j) && cc[(y + j) * msize.x + x + k] > v) local_max = false;
        if (local_max) {
            second = v;
            second_i = i;
        }
    }
    sv[lid] = second;
    si[lid] = second_i;
    reduce_argmax(lid);
    if (lid == 0) {
        double c = double(peak_cc), dx = 0.0, dy = 0.0;
        bool done = false;
        bool full = true;
        for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) full = full && usable(bx + i, by + j);
        if (full) {
            // Least-squares f = a + b x + c y + d x^2 + e x y + g y^2 over the 3x3.
            double sx = 0.0, sy = 0.0, sxy = 0.0, col_side = 0.0, col_mid = 0.0, row_side = 0.0, row_mid = 0.0;
            for (int j = -1; j <= 1; ++j)
                for (int i = -1; i <= 1; ++i) {
                    double v = double(cc[(by + j) * msize.x + bx + i]);
                    sx += double(i) * v;
                    sy += double(j) * v;
                    sxy += double(i * j) * v;
                    if (i != 0) col_side += v; else col_mid += v;
                    if (j != 0) row_side += v; else row_mid += v;
                }
            double b = sx / 6.0, cy = sy / 6.0, e = sxy / 4.0;
            double d = col_side / 6.0 - col_mid / 3.0, g = row_side / 6.0 - row_mid / 3.0;
            double det = 4.0 * d * g - e * e;
            if (d < 0.0 && det > 0.0) {
                double vx = -(2.0 * g * b - e * cy) / det, vy = -(2.0 * d * cy - e * b) / det;
                if (abs(vx) <= 1.0 && abs(vy) <= 1.0) {
                    dx = vx;
                    dy = vy;
                    done = true;
                }
            }
        }
        if (!done) {  // separable parabolas through the peak and its neighbours on each axis
            if (usable(bx - 1, by) && usable(bx + 1, by))
                dx = vertex_offset(double(cc[by * msize.x + bx - 1]), c, double(cc[by * msize.x + bx + 1]));
            if (usable(bx, by - 1) && usable(bx, by + 1))
                dy = vertex_offset(double(cc[(by - 1) * msize.x + bx]), c, double(cc[(by + 1) * msize.x + bx]));
        }
        res[0] = 1.0;
        res[1] = double(bx);
        res[2] = double(by);
        res[3] = c;
        res[4] = dx;
        res[5] = dy;
        res[6] = si[0] >= 0 ? double(sv[0]) : -1.0;
        res[7] = double(si[0]);
    }
}
