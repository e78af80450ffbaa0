#version 450
// The sky gradient, interpolated in linear light (see background.vert).
layout(location = 0) in vec3 in_color;
layout(location = 0) out vec4 out_color;
void main() {
    out_color = vec4(in_color, 1.0);
}
