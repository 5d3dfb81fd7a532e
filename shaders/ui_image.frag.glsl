#version 450 core
in vec2 v_uv;
in vec4 v_color;
layout(binding = 0) uniform sampler2D image;
uniform float level;
uniform float window;
uniform int colormap;
out vec4 frag;
void main() {
    float v = texture(image, v_uv).r;
    float t = clamp((v - (level - 0.5 * window)) / max(window, 1e-30), 0.0, 1.0);
    vec3 c = vec3(t);
    if (colormap == 1) c = clamp(vec3(3.0 * t, 3.0 * t - 1.0, 3.0 * t - 2.0), 0.0, 1.0);
    frag = vec4(c * v_color.rgb, v_color.a);
}
