#version 450
// The environment behind a gem (`optics = "gem"`): a full-screen triangle whose fragments look
// the environment up along their view rays. Drawn with the crystal's push block and viewport
// (guard band included), so the rays are the crystal's. Each vertex unprojects a point of its
// ray; the homogeneous points interpolate linearly across the screen and each fragment
// divides, which is exact.
#include "push_constants.glsl"
layout(location = 0) noperspective out vec4 v_ray_point;
void main() {
    vec2 uv = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    vec2 clip = uv * 2.0 - 1.0;
    v_ray_point = inverse(pc.view_proj) * vec4(clip, 0.5, 1.0);
    gl_Position = vec4(clip, 1.0, 1.0);
}
