#version 450
// The example hosts' own geometry: a square floor at height `height`, drawn before the
// crystal into the same depth buffer.
layout(push_constant, std430) uniform FloorPush {
    mat4 view_proj;  // world to clip
    float height;    // the floor's y
    float half_size; // half its side
} pc;
layout(location = 0) out vec2 out_xz;
void main() {
    const vec2 corners[6] = vec2[](vec2(-1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0),
                                   vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(1.0, -1.0));
    vec2 xz = corners[gl_VertexIndex] * pc.half_size;
    out_xz = xz;
    gl_Position = pc.view_proj * vec4(xz.x, pc.height, xz.y, 1.0);
}
