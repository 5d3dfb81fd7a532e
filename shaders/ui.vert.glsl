#version 450 core
layout(location = 0) in vec2 pos_px;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec4 color;
uniform vec2 fb_size;
out vec2 v_uv;
out vec4 v_color;
void main() {
    v_uv = uv;
    v_color = color;
    gl_Position = vec4(pos_px.x / fb_size.x * 2.0 - 1.0, 1.0 - pos_px.y / fb_size.y * 2.0, 0.0, 1.0);
}
