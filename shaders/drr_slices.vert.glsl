#version 450
// Two-directional slice rendering (paper, III.A): one quad per voxel plane, instanced.
// Instances [0, planes.x) are the planes i = const ("set x"), the rest j = const ("set y").
// Each quad covers the plane's part of the texture box; index_to_clip is the view's
// perspective projection composed with the grid's index -> world map.
uniform mat4 index_to_clip;
uniform ivec2 planes;      // planes in set x, in set y
uniform ivec3 tex_origin;  // volume index of the first texel of the uploaded box
uniform ivec3 tex_size;

out vec3 p_index;          // index-space point on the plane (perspective-correct)
flat out int plane_axis;   // 0: set x, 1: set y
flat out float plane_coord;

void main() {
    int inst = gl_InstanceID;
    int axis = inst < planes.x ? 0 : 1;
    int plane = axis == 0 ? inst : inst - planes.x;
    vec3 lo = vec3(tex_origin) - 0.5, hi = vec3(tex_origin + tex_size) - 0.5;
    vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));  // strip order
    vec3 p;
    float c = float(tex_origin[axis] + plane);
    if (axis == 0)
        p = vec3(c, mix(lo.y, hi.y, corner.x), mix(lo.z, hi.z, corner.y));
    else
        p = vec3(mix(lo.x, hi.x, corner.x), c, mix(lo.z, hi.z, corner.y));
    p_index = p;
    plane_axis = axis;
    plane_coord = c;
    gl_Position = index_to_clip * vec4(p, 1.0);
}
