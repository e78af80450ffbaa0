#version 450
// The benchmark's baseline: the crystal's geometry and pipeline state with a flat colour.
#include "push_constants.glsl"
#include "color.glsl"
layout(location = 0) in vec3 in_object;
layout(location = 1) in vec3 in_sphere;
layout(location = 0) out vec4 out_color;
void main() {
    out_color = vec4(unpack_color(pc.main_color), 0.8);
}
