#version 450
// Tessellated path: puts each generated vertex on the unit sphere and displaces it.
#define CRYSTAL_VERTEX_STAGE
#define CRYSTAL_CONSTANTS_IN
#include "crystal_varyings.glsl"
// `cw` with the upper-left domain origin emits triangles in the patch's own winding
// (counter-clockwise seen from outside); `ccw` would flip every triangle.
layout(triangles, equal_spacing, cw) in;
layout(location = 0) in vec3 in_position[];
void main() {
    // `precise` keeps the sum's rounding the same on both patches that share an edge.
    precise vec3 flat_point = gl_TessCoord.x * in_position[0] + gl_TessCoord.y * in_position[1]
        + gl_TessCoord.z * in_position[2];
    vec3 object = emit_crystal_vertex(normalize(flat_point), p_constants);
    gl_Position = pc.view_proj * vec4(object, 1.0);
}
