#version 450
// Tessellated path: puts each generated vertex on the unit sphere and displaces it.
#define CRYSTAL_VERTEX_STAGE
#define CRYSTAL_CONSTANTS_IN
#include "crystal_varyings.glsl"
// `cw` with the upper-left domain origin emits triangles in the patch's own winding
// (counter-clockwise seen from outside); `ccw` would flip every triangle.
layout(triangles, equal_spacing, cw) in;
layout(location = 0) in vec3 in_position[];

// The arc between two patch corners, in radians.
float arc(vec3 a, vec3 b) {
    return acos(clamp(dot(a, b), -1.0, 1.0));
}

// The length of the generated edges around this vertex, in radians of the unit sphere, from
// what every patch sharing the vertex sees alike: on a patch edge that edge's own level (its
// neighbour has the same), inside the patch the coarsest of its edges (the transition rings
// join the inner levels to the outer ones), at a patch corner the highest level's spacing
// (five patches with their own levels meet there).
float generated_spacing() {
    vec3 t = gl_TessCoord;
    int zeros = int(t.x == 0.0) + int(t.y == 0.0) + int(t.z == 0.0);
    if (zeros >= 2) {
        return ICOSAHEDRON_EDGE_ARC / float(pc_tess_level());
    }
    float s0 = arc(in_position[1], in_position[2]) / gl_TessLevelOuter[0];
    float s1 = arc(in_position[2], in_position[0]) / gl_TessLevelOuter[1];
    float s2 = arc(in_position[0], in_position[1]) / gl_TessLevelOuter[2];
    if (t.x == 0.0) {
        return s0;
    }
    if (t.y == 0.0) {
        return s1;
    }
    if (t.z == 0.0) {
        return s2;
    }
    return max(max(s0, s1), s2);
}

void main() {
    // `precise` keeps the sum's rounding the same on both patches that share an edge.
    precise vec3 flat_point = gl_TessCoord.x * in_position[0] + gl_TessCoord.y * in_position[1]
        + gl_TessCoord.z * in_position[2];
    vec3 object = emit_crystal_vertex(normalize(flat_point), generated_spacing(), p_constants);
    gl_Position = pc.view_proj * vec4(object, 1.0);
}
