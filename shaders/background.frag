#version 450
// A vertical sky gradient, interpolated in linear light.
#include "background_push.glsl"
#include "color.glsl"
layout(location = 0) in float in_v;
layout(location = 0) out vec4 out_color;
void main() {
    vec3 top = unpack_color(bg.top_color);
    vec3 bottom = unpack_color(bg.bottom_color);
    out_color = vec4(mix(top, bottom, clamp(in_v, 0.0, 1.0)), 1.0);
}
