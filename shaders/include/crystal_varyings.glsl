// What the displacing stage (crystal.tese, mesh.vert) hands the fragment stages. Define
// CRYSTAL_VERTEX_STAGE before including it in the displacing stage.
#ifndef CRYSTAL_VARYINGS_GLSL
#define CRYSTAL_VARYINGS_GLSL

#ifdef CRYSTAL_VERTEX_STAGE
#define VARYING out
#else
#define VARYING in
#endif

// Every location costs lavapipe setup and binning work per triangle, so the interface is kept
// small: the fragment stages rebuild what they need from v_position.
// The point of the triangle (object space). Its direction is the point of the unit sphere the
// fragment's facet is found at: the direction of the rasterised point itself (an interpolated
// sphere point would lag behind it wherever the vertices' heights differ).
layout(location = 0) VARYING vec3 v_position;
// How many sites a vertex hands its fragments (voronoi_candidates): the nearest and those whose
// bisectors with it are nearest. Measured against the exact surface (seed, 512x512,
// tessellated, wrong-facet share, 8 segments per cell): 4 sites 1.80 %, 6 sites 1.40 %, 8
// sites 1.35 % (the full noise in every fragment about 1.3 %), the 1280x720 frame about 12 %
// (6) and 15 % (8) dearer than with 4; with the final levels and snap radius, 6 sites 0.97 %
// and 7 sites 0.94 % (emerald 1.20 and 1.16 %) for about 3 % of the frame.
#define CANDIDATE_SITES 7
// The vertex's candidate sites (voronoi_candidates) in noise coordinates (sphere point x cell
// density), the nearest first; w is the site's cell value.
layout(location = 1) flat VARYING vec4 v_sites[CANDIDATE_SITES];
// Colours in linear light, decoded once per vertex instead of in every fragment. v_albedo is
// the finished albedo in the blend colour mode (base and main colour mixed), the main colour in
// the noise mode and the base colour in the cells mode; v_base_color is read in the noise mode
// only.
layout(location = 1 + CANDIDATE_SITES + 0) flat VARYING vec3 v_albedo;
layout(location = 1 + CANDIDATE_SITES + 1) flat VARYING vec3 v_base_color;
layout(location = 1 + CANDIDATE_SITES + 2) flat VARYING vec3 v_specular_color;
layout(location = 1 + CANDIDATE_SITES + 3) flat VARYING vec3 v_light_color;
layout(location = 1 + CANDIDATE_SITES + 4) flat VARYING vec3 v_ambient_color;
layout(location = 1 + CANDIDATE_SITES + 5) flat VARYING vec3 v_light_dir;

#include "spec_constants.glsl"
#ifndef CRYSTAL_VERTEX_STAGE
// 0 for every input the displacing stage writes, read at the cost of a few instructions: the
// fragment stages that do not need the candidates (the reference, the flat baseline) add it
// so that every variant consumes the varyings the default one does in the same colour mode,
// and the vertex work stays equal.
// Every component is read: a driver may drop the vertex work behind components nobody reads.
float sum_abs(vec3 v) { return abs(v.x) + abs(v.y) + abs(v.z); }
float sum_abs(vec4 v) { return abs(v.x) + abs(v.y) + abs(v.z) + abs(v.w); }
float read_candidates() {
    float sites = 0.0;
    float values = 0.0;
    for (int i = 0; i < CANDIDATE_SITES; ++i) {
        sites += sum_abs(v_sites[i].xyz);
        values += abs(v_sites[i].w);
    }
    return min(sites + (COLOR_MODE == COLOR_MODE_CELLS ? values : 0.0), 0.0);
}
#endif

#ifdef CRYSTAL_VERTEX_STAGE
#include "push_constants.glsl"
#include "voronoi.glsl"
#include "crystal_constants.glsl"

// 1: the default (adaptive tessellation, patch culling, vertices snapped onto the creases);
// 0: the reference, the original's fixed mesh. Mirrored by `core::renderer::spec_id::ADAPTIVE`.
layout(constant_id = 2) const bool ADAPTIVE = true;

// How far a vertex may move onto a crease or a junction of creases, in generated edges: at
// least half an edge, so that every edge crossing a crease has an end that moves onto it, and
// at least the circumradius of a triangle (0.58 edges), so that every triangle holding a
// junction has a corner that moves onto it. Above those: generated edges on the sphere are up
// to 1.2 times the nominal spacing away from the patch corners. Measured against the exact
// surface (512x512, tessellated, wrong-facet share, seed / emerald): 0.8 edges 1.03 / 1.30 %,
// 0.9 0.96 / 1.28 %, 1.0 0.97 / 1.20 %, 1.2 1.02 / 1.24 %. Mirrored by
// `core::creases::SNAP_EDGES`.
const float SNAP_EDGES = 1.0;
// The arc of an icosahedron edge on the unit sphere, acos(1 / sqrt(5)).
const float ICOSAHEDRON_EDGE_ARC = 1.1071487;

// Displaces a point of the unit sphere and writes every varying; returns the surface point.
// `spacing` is the length of the generated edges around the point, in radians of the unit
// sphere: the point snaps onto a crease within SNAP_EDGES of them (none in the reference).
vec3 emit_crystal_vertex(vec3 sphere_point, float spacing, CrystalConstants c) {
    vec4 sites[CANDIDATE_SITES];
    vec3 snapped;
    float snap_radius = ADAPTIVE ? SNAP_EDGES * spacing * pc.cell_density : 0.0;
    Voronoi noise = voronoi_candidates(sphere_point * pc.cell_density, pc.seed, snap_radius,
                                       sites, snapped);
    sphere_point = normalize(snapped);
    vec3 object = sphere_point * (1.0 + pc.displacement * noise.edge);
    v_position = object;
    for (int i = 0; i < CANDIDATE_SITES; ++i) {
        v_sites[i] = sites[i];
    }
    v_albedo = c.albedo;
    v_base_color = c.base_color;
    v_specular_color = c.specular_color;
    v_light_color = c.light_color;
    v_ambient_color = c.ambient_color;
    v_light_dir = c.light_dir;
    return object;
}
#endif

#endif
