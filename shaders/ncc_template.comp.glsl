#version 450
// The zero-mean template f' for the NCC passes, made where the template is (one workgroup, in
// double), in two dispatches:
//  MEAN:      stats[0] = mean of f.
//  default:   f' = float(f - mean); back come the mean, sum (f - mean)² (exact, for the flat
//             test), and the sum and squared norm of the float values f' the map will use.
// The mean goes through a buffer between dispatches, not shared memory: on llvmpipe a value
// reduced in shared memory reached only the first SIMD group after barrier().
layout(local_size_x = 128) in;
layout(std430, binding = 0) readonly buffer Src { float f[]; };
layout(std430, binding = 2) writeonly buffer Dst { float fz[]; };
layout(std430, binding = 3) buffer Result { double result[]; };
layout(std430, binding = 4) readonly buffer Stats { double stats[]; };
uniform int n;

shared double red[128];
#define lid int(gl_LocalInvocationID.x)

// Sum over the workgroup; the total is valid in invocation 0 only.
double reduce_sum(double v) {
    red[lid] = v;
    barrier();
    for (int s = 64; s > 0; s >>= 1) {
        if (lid < s) red[lid] += red[lid + s];
        barrier();
    }
    return red[0];
}

void main() {
#if defined(MEAN)
    double total = 0.0;
    for (int i = lid; i < n; i += 128) total += double(f[i]);
    total = reduce_sum(total);
    if (lid == 0) result[0] = total / double(n);
#else
    double mean = stats[0];
    double a2_exact = 0.0, fsum = 0.0, a2 = 0.0;
    for (int i = lid; i < n; i += 128) {
        double d = double(f[i]) - mean;
        float z = float(d);
        fz[i] = z;
        a2_exact += d * d;
        fsum += double(z);
        a2 += double(z) * double(z);
    }
    a2_exact = reduce_sum(a2_exact);
    fsum = reduce_sum(fsum);
    a2 = reduce_sum(a2);
    if (lid == 0) {
        result[0] = mean;
        result[1] = a2_exact;
        result[2] = fsum;
        result[3] = a2;
    }
#endif
}
