#version 450
// The render-to-texture NCC numerator (paper, section V): one quad over the whole map per
// template row (instance = row), summed into the float render target by additive blending.
flat out int row;
void main() {
    row = gl_InstanceID;
    gl_Position = vec4(float((gl_VertexID & 1) * 2 - 1), float((gl_VertexID >> 1) * 2 - 1), 0.0, 1.0);
}
