#version 450
// Mesh path (the original's approach): a CPU-subdivided icosphere displaced per vertex.
#include "push_constants.glsl"
#include "voronoi.glsl"
layout(location = 0) in vec3 in_position;  // on the unit sphere
layout(location = 0) out vec3 out_object;
layout(location = 1) out vec3 out_sphere;
layout(location = 2) out float out_edge;
layout(location = 3) flat out ivec3 out_cell;
layout(location = 4) flat out uint out_neighbours;
void main() {
    Voronoi noise = voronoi_candidates(in_position * pc.cell_density, pc.seed, out_cell,
                                       out_neighbours);
    vec3 object = in_position * (1.0 + pc.displacement * noise.edge);
    out_object = object;
    out_edge = noise.edge;
    out_sphere = in_position;
    gl_Position = pc.view_proj * vec4(object, 1.0);
}
