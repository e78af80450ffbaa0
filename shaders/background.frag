#version 450
// The sky gradient, interpolated in linear light (see background.vert).
#include "output.glsl"
layout(location = 0) in vec3 in_color;
void main() {
    write_output(vec4(in_color, 1.0));
}
