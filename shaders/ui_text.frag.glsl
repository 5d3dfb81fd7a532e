#version 450 core
in vec2 v_uv;
in vec4 v_color;
layout(binding = 0) uniform sampler2D font;
out vec4 frag;
void main() { frag = vec4(v_color.rgb, v_color.a * texture(font, v_uv).r); }
