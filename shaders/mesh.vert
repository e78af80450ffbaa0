#version 450
// Mesh path (the original's approach): a CPU-subdivided icosphere displaced per vertex.
#include "push_constants.glsl"
#include "voronoi.glsl"
layout(location = 0) in vec3 in_position;  // on the unit sphere
layout(location = 0) out vec3 out_object;
layout(location = 1) out vec3 out_sphere;
void main() {
    vec3 object = crystal_surface(in_position, pc.cell_density, pc.displacement, pc.seed);
    out_object = object;
    out_sphere = in_position;
    gl_Position = pc.view_proj * vec4(object, 1.0);
}
