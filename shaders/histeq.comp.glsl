#version 450
// Rank-based histogram equalisation of a float image (tracking/intensify.h): each pixel
// becomes (rank + 0.5) / n, ties sharing their mean rank, i.e. (#less + #equal / 2) / n.
// Each invocation counts over the whole image, streamed through shared memory in blocks.
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Src { float img[]; };
layout(std430, binding = 1) writeonly buffer Dst { float outv[]; };
uniform int n;
shared float block[256];

void main() {
    int i = int(gl_GlobalInvocationID.x);
    int lid = int(gl_LocalInvocationID.x);
    float v = i < n ? img[i] : 0.0;
    uint less = 0u, equal = 0u;
    for (int base = 0; base < n; base += 256) {
        block[lid] = base + lid < n ? img[base + lid] : 0.0;
        barrier();
        int m = min(256, n - base);
        for (int k = 0; k < m; ++k) {
            less += block[k] < v ? 1u : 0u;
            equal += block[k] == v ? 1u : 0u;
        }
        barrier();
    }
    if (i < n) outv[i] = float((double(less) + 0.5 * double(equal)) / double(n));
}
