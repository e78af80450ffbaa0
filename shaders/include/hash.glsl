// Integer hash of integer lattice cells: the same bits on every device and on the CPU.
// pcg3d from Jarzynski & Olano, "Hash Functions for GPU Rendering", JCGT 9(3), 2020.
// Mirrored once in Rust by `src/core/noise.rs`.
#ifndef HASH_GLSL
#define HASH_GLSL

uvec3 pcg3d(uvec3 v) {
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v ^= v >> 16u;
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    return v;
}

// The lattice cell's hash for a seed; each seed is a different crystal.
uvec3 cell_hash(ivec3 cell, uint seed) {
    return pcg3d(uvec3(cell) ^ (uvec3(0x9e3779b9u, 0x85ebca6bu, 0xc2b2ae35u) * seed));
}

// Top 24 bits to [0, 1): exact in single precision.
vec3 hash_to_unit(uvec3 h) {
    return vec3(h >> 8u) * (1.0 / 16777216.0);
}

#endif
