#version 450
// The benchmark's baseline: the crystal's geometry and pipeline state with a flat colour.
#include "push_constants.glsl"
#include "color.glsl"
layout(location = 0) in vec3 in_object;
layout(location = 1) in vec3 in_sphere;
layout(location = 2) in float in_edge;
layout(location = 3) flat in ivec3 in_cell;
layout(location = 4) flat in uint in_neighbours;
layout(location = 0) out vec4 out_color;
void main() {
    // Every input is >= 0 where it is read, so `keep` is 0; it keeps the inputs consumed, so
    // the interface (and the vertex work) is the crystal's.
    float keep = min(in_edge, 0.0) + min(abs(in_object.x) + abs(in_sphere.x), 0.0)
        + min(abs(float(in_cell.x)) + float(in_neighbours), 0.0);
    out_color = vec4(unpack_color(pc.main_color), 0.8 + keep);
}
