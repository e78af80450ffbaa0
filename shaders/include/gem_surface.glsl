// The exact surface's normal where a gem's ray meets the crystal: the facet's surface
// `1 + D (w - k u.n)` differentiated, from the facet's bisector normal n (noise space). The
// GPU mirror of `GemGeometry::normal_at` and `Shape::normal` in `src/core/optics.rs`.
#ifndef GEM_SURFACE_GLSL
#define GEM_SURFACE_GLSL

#include "push_constants.glsl"

// The outward unit normal of the facet of bisector normal `n` at surface point q.
vec3 gem_normal(vec3 q, vec3 n) {
    float rho = length(q);
    vec3 u = q / rho;
    return normalize(u + (pc.displacement * pc.cell_density / rho) * (n - dot(n, u) * u));
}

#endif
