#version 450
// out = proj - (a·drr + b), with (a, b) from the fit buffer (or a = 1, b = 0: plain difference).
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Drr { float drr[]; };
layout(std430, binding = 1) readonly buffer Proj { float proj[]; };
layout(std430, binding = 2) readonly buffer Fit { double fit[4]; };
layout(std430, binding = 3) writeonly buffer Dst { float outv[]; };
uniform int n;
uniform int use_fit;

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= n) return;
    double a = use_fit != 0 ? fit[0] : 1.0, b = use_fit != 0 ? fit[1] : 0.0;
    outv[i] = float(double(proj[i]) - (a * double(drr[i]) + b));
}
