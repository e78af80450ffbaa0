// The exact surface where a gem's ray meets the crystal: a facet's surface is the radius
// `1 + D (w - k u.n)` over the unit sphere (u the direction, n the facet's bisector normal in
// noise space, w its offset, k the cell density, D the displacement). Its normal at a hit, the
// GPU mirror of `GemGeometry::normal_at` and `Shape::normal` in `src/core/optics.rs`, and the
// view ray's hit on the mesh refined onto it (on the CPU the first hit is `ExactSurface`'s).
#ifndef GEM_SURFACE_GLSL
#define GEM_SURFACE_GLSL

#include "push_constants.glsl"
#include "bvh.glsl"

// The outward unit normal of the facet of bisector normal `n` at surface point q.
vec3 gem_normal(vec3 q, vec3 n) {
    float rho = length(q);
    vec3 u = q / rho;
    return normalize(u + (pc.displacement * pc.cell_density / rho) * (n - dot(n, u) * u));
}

// A facet's surface along the ray: g(s) = |q| - 1 - D (w - k q.n / |q|), q = o + s d, and
// its slope dg/ds.
vec2 facet_g(vec3 n, float w, vec3 o, vec3 d, float s) {
    float D = pc.displacement;
    float k = pc.cell_density;
    vec3 q = o + s * d;
    float rho = length(q);
    float qn = dot(q, n);
    float qd = dot(q, d);
    return vec2(rho - 1.0 - D * (w - k * qn / rho),
                qd / rho + D * k * (dot(d, n) / rho - qn * qd / (rho * rho * rho)));
}

// The offset w of the facet of normal n through surface point v: |v| = 1 + D (w - k v.n/|v|).
float facet_offset(vec3 v, vec3 n) {
    float rho = length(v);
    return pc.displacement > 0.0
        ? (rho - 1.0) / pc.displacement + pc.cell_density * dot(v, n) / rho
        : 0.0;
}

// The point where the ray o + s d (unit d) that meets triangle `triangle` (facet normal n) of
// the mesh at t meets the facet's exact surface: Newton's method from t, the facet's offset
// the median of its corners' (a corner snapped onto a crease may lie on a neighbour's
// surface); the mesh's point where Newton's method does not settle within 0.05 of it.
vec3 gem_refine(vec3 o, vec3 d, float t, uint triangle, vec3 n) {
    uint w0 = floatBitsToUint(gem_bvh.words[0].y) + 3u * triangle;
    vec3 v0 = gem_bvh.words[w0].xyz;
    float a = facet_offset(v0, n);
    float b = facet_offset(v0 + gem_bvh.words[w0 + 1u].xyz, n);
    float c = facet_offset(v0 + gem_bvh.words[w0 + 2u].xyz, n);
    float w = max(min(a, b), min(max(a, b), c));
    float s = t;
    [[unroll]] for (int i = 0; i < 4; ++i) {
        vec2 g = facet_g(n, w, o, d, s);
        s = abs(g.y) > 1e-6 ? s - g.x / g.y : s;
    }
    vec2 g = facet_g(n, w, o, d, s);
    return abs(s - t) < 0.05 && abs(g.x) < 1e-4 ? o + s * d : o + t * d;
}

#endif
