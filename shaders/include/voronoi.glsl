// 3D Voronoi noise: nearest feature point distance F1, the nearest cell's random value r and
// the edge distance E (distance to the nearest bisector plane), all in cell units.
// Mirrored once in Rust by `src/noise.rs`.
#ifndef VORONOI_GLSL
#define VORONOI_GLSL

#include "hash.glsl"

struct Voronoi {
    float f1;     // distance to the nearest feature point
    float value;  // the nearest cell's random value in [0, 1)
    float edge;   // distance to the nearest cell border
};

Voronoi voronoi(vec3 x, uint seed) {
    vec3 base = floor(x);
    ivec3 cell = ivec3(base);
    vec3 local = x - base;

    // First pass: the nearest feature point over the 3x3x3 cells around floor(x).
    float best_d2 = 1e30;
    ivec3 best_offset = ivec3(0);
    vec3 best_vec = vec3(0.0);
    for (int k = -1; k <= 1; ++k) {
        for (int j = -1; j <= 1; ++j) {
            for (int i = -1; i <= 1; ++i) {
                ivec3 offset = ivec3(i, j, k);
                vec3 to_point = vec3(offset) + hash_to_unit(cell_hash(cell + offset, seed)) - local;
                float d2 = dot(to_point, to_point);
                if (d2 < best_d2) {
                    best_d2 = d2;
                    best_offset = offset;
                    best_vec = to_point;
                }
            }
        }
    }

    // Second pass: the distance to the bisector plane between the nearest point and each other.
    float edge = 1e30;
    for (int k = -1; k <= 1; ++k) {
        for (int j = -1; j <= 1; ++j) {
            for (int i = -1; i <= 1; ++i) {
                ivec3 offset = ivec3(i, j, k);
                if (offset == best_offset) {
                    continue;
                }
                vec3 to_point = vec3(offset) + hash_to_unit(cell_hash(cell + offset, seed)) - local;
                vec3 between = to_point - best_vec;
                edge = min(edge, dot(0.5 * (best_vec + to_point), normalize(between)));
            }
        }
    }

    uvec3 h = pcg3d(cell_hash(cell + best_offset, seed));
    Voronoi result;
    result.f1 = sqrt(best_d2);
    result.value = float(h.x >> 8u) * (1.0 / 16777216.0);
    result.edge = max(edge, 0.0);
    return result;
}

// The crystal's surface: a point of the unit sphere pushed out along its normal by
// displacement x edge distance. Shared by the tessellation and the mesh paths.
vec3 crystal_surface(vec3 sphere_point, float cell_density, float displacement, uint seed) {
    float e = voronoi(sphere_point * cell_density, seed).edge;
    return sphere_point * (1.0 + displacement * e);
}

#endif
