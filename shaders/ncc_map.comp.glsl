#version 450
// NCC map over candidate top-left positions (paper, section V, eq. 4), two numerator strategies:
//  - default: direct, one invocation per candidate summing f'(s,t)·(w - c) over the template;
//  - TILED: 16x16 candidates per workgroup share the target tile and a 16x16 template block
//    in shared memory, the template walked block by block (any template size);
//  - NUMERATOR_TEXTURE: the numerator sum f'·(w - shift) computed elsewhere (the blend
//    strategy's render target, texel = map entry); this pass only adds the denominators;
//  - NUMERATOR_BUFFER: the same sum from the FFT strategy's inverse transform (real parts of a
//    num_row-wide complex double grid indexed by target position, times num_scale).
// f' is the zero-mean template (float). The target w is the raw float image; c is a shift close
// to the window mean so float products stay small; the exact covariance is recovered as
//   sum f'(w - mean) = sum f'(w - c) - (mean - c)·sum f'      (sum f' in double, ~0).
// Denominators: window sums from the double SATs of (w - shift); where that difference loses
// digits (variance below 1e-8 of the image energy) the window is recomputed by a two-pass
// double sum, as tracking/ncc.cpp does. Flat windows (std <= 1e-7 |mean|) get CC 0 and a flag.
layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, binding = 0) readonly buffer Target { float tgt[]; };
layout(std430, binding = 1) readonly buffer Sum1 { double s1[]; };
layout(std430, binding = 2) readonly buffer Sum2 { double s2[]; };
layout(std430, binding = 3) readonly buffer Templ { float tpl[]; };
layout(std430, binding = 4) writeonly buffer Map { float cc[]; };
layout(std430, binding = 5) writeonly buffer Flat { uint flat_flag[]; };
uniform ivec2 tsize;        // target width, height
uniform ivec2 psize;        // template width, height
uniform ivec2 cand_origin;  // target pixel of map entry (0, 0)
uniform ivec2 cand_size;
uniform double shift;       // the SATs hold w - shift
uniform double total_sq;    // sum over the target of (w - shift)^2
uniform double templ_sum;   // sum of f' (the float values), in double
uniform double templ_norm;  // sqrt(sum f'^2)
uniform int flat_template;

const double kFlatRelative = 1e-7;    // = kNccFlatRelative of tracking/ncc.h
const double kCancellation = 1e-8;

double box(int which, int x, int y) {
    int W1 = tsize.x + 1;
    int a = y * W1 + x, b = y * W1 + x + psize.x, c = (y + psize.y) * W1 + x, d = (y + psize.y) * W1 + x + psize.x;
    if (which == 1) return s1[d] - s1[b] - s1[c] + s1[a];
    return s2[d] - s2[b] - s2[c] + s2[a];
}

// Mean (shifted) and n·variance of the window at top-left (x, y).
void window_stats(int x, int y, out double mean_s, out double var_n) {
    double n = double(psize.x) * double(psize.y);
    double a = box(1, x, y), b = box(2, x, y);
    mean_s = a / n;
    var_n = b - a * a / n;
    if (!(var_n > kCancellation * total_sq)) {
        double m = 0.0;
        for (int t = 0; t < psize.y; ++t)
            for (int u = 0; u < psize.x; ++u) m += double(tgt[(y + t) * tsize.x + x + u]) - shift;
        m /= n;
        double v = 0.0;
        for (int t = 0; t < psize.y; ++t)
            for (int u = 0; u < psize.x; ++u) {
                double d = double(tgt[(y + t) * tsize.x + x + u]) - shift - m;
                v += d * d;
            }
        mean_s = m;
        var_n = v;
    }
}

#ifdef NUMERATOR_TEXTURE
layout(binding = 0) uniform sampler2D num_tex;
#endif
#ifdef NUMERATOR_BUFFER
layout(std430, binding = 6) readonly buffer Num { dvec2 num[]; };
uniform int num_row;
uniform double num_scale;
#endif

#ifdef TILED
const int B = 16;                 // candidates per side = template block side
shared float tile_w[(2 * B - 1) * (2 * B - 1)];
shared float tile_f[B * B];
#endif

void main() {
    ivec2 local = ivec2(gl_LocalInvocationID.xy);
    ivec2 m = ivec2(gl_GlobalInvocationID.xy);
    bool inside = m.x < cand_size.x && m.y < cand_size.y;
    int x = cand_origin.x + min(m.x, cand_size.x - 1), y = cand_origin.y + min(m.y, cand_size.y - 1);
    double n = double(psize.x) * double(psize.y);
    double mean_s, var_n;
    window_stats(x, y, mean_s, var_n);
    double mean = shift + mean_s;

#ifdef TILED
    // One shift per workgroup: the mean of its first candidate's window.
    ivec2 g0 = cand_origin + ivec2(gl_WorkGroupID.xy) * B;
    double g_mean_s, g_var;
    window_stats(g0.x, g0.y, g_mean_s, g_var);
    float c = float(shift + g_mean_s);
    double acc = 0.0;
    const int TW = 2 * B - 1;
    for (int by = 0; by < psize.y; by += B) {
        for (int bx = 0; bx < psize.x; bx += B) {
            int fu = bx + local.x, fv = by + local.y;
            tile_f[local.y * B + local.x] = (fu < psize.x && fv < psize.y) ? tpl[fv * psize.x + fu] : 0.0;
            for (int i = local.y * B + local.x; i < TW * TW; i += B * B) {
                int tx = g0.x + bx + i % TW, ty = g0.y + by + i / TW;
                tile_w[i] = (tx < tsize.x && ty < tsize.y) ? tgt[ty * tsize.x + tx] - c : 0.0;
            }
            barrier();
            float part = 0.0;
            for (int v = 0; v < B; ++v)
                for (int u = 0; u < B; ++u) part += tile_f[v * B + u] * tile_w[(local.y + v) * TW + local.x + u];
            acc += double(part);
            barrier();
        }
    }
#elif defined(NUMERATOR_BUFFER)
    float c = float(shift);
    double acc = inside ? num[y * num_row + x].x * num_scale : 0.0;
#elif defined(NUMERATOR_TEXTURE)
    float c = float(shift);
    double acc = inside ? double(texelFetch(num_tex, m, 0).r) : 0.0;
#else
    float c = float(mean);
    double acc = 0.0;
    if (inside && flat_template == 0) {
        for (int t = 0; t < psize.y; ++t) {
            float row = 0.0;
            int base = (y + t) * tsize.x + x;
            for (int u = 0; u < psize.x; ++u) row += tpl[t * psize.x + u] * (tgt[base + u] - c);
            acc += double(row);
        }
    }
#endif
    if (!inside) return;
    int i = m.y * cand_size.x + m.x;
    bool flat_window = !(var_n > 0.0) || sqrt(var_n / n) <= kFlatRelative * abs(mean);
    flat_flag[i] = flat_window ? 1u : 0u;
    if (flat_window || flat_template != 0) {
        cc[i] = 0.0;
        return;
    }
    double cov = acc - (mean - double(c)) * templ_sum;
    cc[i] = float(clamp(cov / (templ_norm * sqrt(var_n)), -1.0, 1.0));
}
