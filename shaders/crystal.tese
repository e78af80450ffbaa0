#version 450
#include "push_constants.glsl"
#include "voronoi.glsl"
// `cw` with the upper-left domain origin emits triangles in the patch's own winding
// (counter-clockwise seen from outside); `ccw` would flip every triangle.
layout(triangles, equal_spacing, cw) in;
layout(location = 0) in vec3 in_position[];
layout(location = 0) out vec3 out_object;  // displaced surface point
layout(location = 1) out vec3 out_sphere;  // the undisplaced point on the unit sphere
layout(location = 2) out float out_edge;   // Voronoi edge distance at this vertex
layout(location = 3) flat out ivec3 out_cell;      // nearest cell (see voronoi_candidates)
layout(location = 4) flat out uint out_neighbours; // its three nearest-bisector neighbours
void main() {
    // `precise` keeps the sum's rounding the same on both patches that share an edge.
    precise vec3 flat_point = gl_TessCoord.x * in_position[0] + gl_TessCoord.y * in_position[1]
        + gl_TessCoord.z * in_position[2];
    vec3 sphere_point = normalize(flat_point);
    Voronoi noise = voronoi_candidates(sphere_point * pc.cell_density, pc.seed, out_cell,
                                       out_neighbours);
    vec3 object = sphere_point * (1.0 + pc.displacement * noise.edge);
    out_object = object;
    out_edge = noise.edge;
    out_sphere = sphere_point;
    gl_Position = pc.view_proj * vec4(object, 1.0);
}
