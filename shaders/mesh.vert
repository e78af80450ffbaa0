#version 450
// Mesh path (the original's approach): a CPU-subdivided icosphere displaced per vertex.
#define CRYSTAL_VERTEX_STAGE
#include "crystal_varyings.glsl"
layout(location = 0) in vec3 in_position;  // on the unit sphere
void main() {
    // The icosphere of level L has L segments along each icosahedron edge.
    vec3 object = emit_crystal_vertex(in_position, ICOSAHEDRON_EDGE_ARC / float(pc_tess_level()),
                                      crystal_constants());
    gl_Position = pc.view_proj * vec4(object, 1.0);
}
