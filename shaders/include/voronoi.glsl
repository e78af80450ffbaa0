// 3D Voronoi noise: nearest feature point distance F1, the nearest cell's random value r and
// the edge distance E (distance to the nearest bisector plane), all in cell units.
// Mirrored once in Rust by `src/core/noise.rs`.
#ifndef VORONOI_GLSL
#define VORONOI_GLSL

#include "hash.glsl"
#include "creases.glsl"


struct Voronoi {
    float f1;     // distance to the nearest feature point
    float value;  // the nearest cell's random value in [0, 1)
    float edge;   // distance to the nearest cell border
    // voronoi() only: the facet x lies on and its surroundings. A plane's xyz is the unit normal
    // of a bisector, pointing away from the nearest site, and w its offset in x's coordinates,
    // so w - dot(x, xyz) is the signed distance to it (positive on the nearest site's side).
    vec4 facet;          // the nearest bisector: edge = its distance
    vec4 ridge;          // the second nearest: the facet beyond the nearest ridge
    float across_value;  // the random value of the cell beyond the nearest bisector
};

// The cell's random value in [0, 1): the top 24 bits of a second hash round.
float cell_value(ivec3 cell, uint seed) {
    return float(pcg3d(cell_hash(cell, seed)).x >> 8u) * (1.0 / 16777216.0);
}

// The nearest feature point over the 3x3x3 cells around floor(x).
struct NearestSite {
    ivec3 cell;     // floor(x)
    vec3 local;     // x - floor(x)
    ivec3 offset;   // the nearest site's cell, relative to `cell`
    vec3 to_point;  // from x to the nearest site
    float d2;       // its squared distance
};

NearestSite nearest_site(vec3 x, uint seed) {
    vec3 base = floor(x);
    NearestSite s;
    s.cell = ivec3(base);
    s.local = x - base;
    s.d2 = 1e30;
    s.offset = ivec3(0);
    s.to_point = vec3(0.0);
    for (int k = -1; k <= 1; ++k) {
        for (int j = -1; j <= 1; ++j) {
            for (int i = -1; i <= 1; ++i) {
                ivec3 offset = ivec3(i, j, k);
                vec3 to_point =
                    vec3(offset) + hash_to_unit(cell_hash(s.cell + offset, seed)) - s.local;
                float d2 = dot(to_point, to_point);
                if (d2 < s.d2) {
                    s.d2 = d2;
                    s.offset = offset;
                    s.to_point = to_point;
                }
            }
        }
    }
    return s;
}

Voronoi voronoi(vec3 x, uint seed) {
    // First pass: the nearest feature point.
    NearestSite m = nearest_site(x, seed);

    // Second pass: the distance to the bisector plane between the nearest point and each other,
    // keeping the nearest two (their normals and the nearest one's cell).
    float edge = 1e30;
    float second = 1e30;
    vec3 facet_normal = vec3(0.0, 0.0, 1.0);
    vec3 ridge_normal = vec3(0.0, 0.0, 1.0);
    ivec3 across = m.offset;
    for (int k = -1; k <= 1; ++k) {
        for (int j = -1; j <= 1; ++j) {
            for (int i = -1; i <= 1; ++i) {
                ivec3 offset = ivec3(i, j, k);
                if (offset == m.offset) {
                    continue;
                }
                vec3 to_point =
                    vec3(offset) + hash_to_unit(cell_hash(m.cell + offset, seed)) - m.local;
                vec3 normal = normalize(to_point - m.to_point);
                float d = dot(0.5 * (m.to_point + to_point), normal);
                if (d < edge) {
                    second = edge;
                    ridge_normal = facet_normal;
                    edge = d;
                    facet_normal = normal;
                    across = offset;
                } else if (d < second) {
                    second = d;
                    ridge_normal = normal;
                }
            }
        }
    }

    Voronoi result;
    result.f1 = sqrt(m.d2);
    result.value = cell_value(m.cell + m.offset, seed);
    result.edge = max(edge, 0.0);
    // Distances are measured from x: moving x by t changes them by -dot(t, normal).
    result.facet = vec4(facet_normal, edge + dot(x, facet_normal));
    result.ridge = vec4(ridge_normal, second + dot(x, ridge_normal));
    result.across_value = cell_value(m.cell + across, seed);
    return result;
}

// The nearest feature point only (the first pass): F1 and the nearest cell's value, exact,
// at half the cost of voronoi().
Voronoi voronoi_nearest(vec3 x, uint seed) {
    NearestSite m = nearest_site(x, seed);
    Voronoi result;
    result.f1 = sqrt(m.d2);
    result.value = cell_value(m.cell + m.offset, seed);
    result.edge = 0.0;
    result.facet = vec4(0.0);
    result.ridge = vec4(0.0);
    result.across_value = result.value;
    return result;
}

// The full noise at a vertex, plus what the fragments near it need to recompute it at a
// fraction of the cost: CANDIDATE_SITES sites (the nearest, then the others in the order of
// their bisectors' distance from x), in x's coordinates, each with its cell's random value in
// w. The result's facet and ridge are left 0 (voronoi() only, as the struct says).
// x lies on the sphere of radius k = |x|. With snap_radius > 0 the point also moves onto the
// nearest crease junction of its facet within snap_radius, else onto its nearest crease within
// it (creases.glsl): `snapped` is where it goes (on the same sphere) and the result's edge the
// edge distance there; the candidates stay those of x.
#ifdef CANDIDATE_SITES  // crystal_varyings.glsl: the stages that hand candidates on
Voronoi voronoi_candidates(vec3 x, uint seed, float snap_radius,
                           out vec4 sites[CANDIDATE_SITES], out vec3 snapped) {
    vec3 base = floor(x);
    ivec3 cell = ivec3(base);
    vec3 local = x - base;
    vec3 points[27];
    float dist2[27];
    float best_d2 = 1e30;
    int best = 13;
    for (int n = 0; n < 27; ++n) {
        ivec3 offset = ivec3(n % 3, (n / 3) % 3, n / 9) - 1;
        points[n] = vec3(offset) + hash_to_unit(cell_hash(cell + offset, seed)) - local;
        dist2[n] = dot(points[n], points[n]);
        if (dist2[n] < best_d2) {
            best_d2 = dist2[n];
            best = n;
        }
    }
    vec3 m = points[best];
    // The other candidates: the sites whose bisectors with the nearest are nearest, in order
    // (an insertion that keeps every index constant, so the arrays stay in registers).
    float d[CANDIDATE_SITES - 1];
    int k[CANDIDATE_SITES - 1];
    for (int i = 0; i < CANDIDATE_SITES - 1; ++i) {
        d[i] = 1e30;
        k[i] = best;
    }
    for (int n = 0; n < 27; ++n) {
        // The distance from x (the origin here) to the bisector of m and q is
        // dot((m + q) / 2, normalize(q - m)) = (|q|^2 - |m|^2) / (2 |q - m|).
        vec3 between = points[n] - m;
        float e = n == best ? 1e30
                            : (dist2[n] - best_d2) * 0.5 * inversesqrt(dot(between, between));
        int kn = n;
        for (int i = 0; i < CANDIDATE_SITES - 1; ++i) {
            if (e < d[i]) {
                float te = d[i];
                int tk = k[i];
                d[i] = e;
                k[i] = kn;
                e = te;
                kn = tk;
            }
        }
    }
    // Sites in x's own coordinates (points are relative to x), with their cells' values.
    sites[0] = vec4(x + m, cell_value(cell + (ivec3(best % 3, (best / 3) % 3, best / 9) - 1), seed));
    for (int i = 0; i < CANDIDATE_SITES - 1; ++i) {
        ivec3 o = ivec3(k[i] % 3, (k[i] / 3) % 3, k[i] / 9) - 1;
        sites[i + 1] = vec4(x + points[k[i]], cell_value(cell + o, seed));
    }
    Voronoi result;
    result.f1 = sqrt(best_d2);
    result.value = sites[0].w;
    result.edge = max(d[0], 0.0);
    snapped = x;
    if (snap_radius > 0.0) {
        // The facet's bounds (see creases.glsl), from x: the valley, then a ridge per other
        // bisector; the two nearest along the sphere.
        float sphere = length(x);
        vec3 u = x / sphere;
        vec3 n1 = normalize(points[k[0]] - m);
        float c1 = d[0];
        Bound none = Bound(vec3(0.0), 0.0, 1e30);
        Bound a = none;
        Bound b = none;
        keep_nearest(a, b, n1, c1, u);
        for (int n = 0; n < 27; ++n) {
            if (n != best && n != k[0]) {
                vec3 between = points[n] - m;
                float c = (dist2[n] - best_d2) * 0.5 * inversesqrt(dot(between, between));
                keep_nearest(a, b, normalize(between) - n1, c - c1, u);
            }
        }
        vec3 y;
        bool found = false;
        if (b.dist < snap_radius && crease_junction(x, sphere, a, b, y)) {
            found = dot(y, y) < snap_radius * snap_radius;
        }
        if (!found && a.dist < snap_radius && crease_point(x, sphere, a, y)) {
            found = dot(y, y) < snap_radius * snap_radius;
        }
        if (found) {
            // Only a point on the facet's own boundary: no bound may be broken there (a
            // plane's crease may lie beyond another's, where the facet has ended).
            float e = c1 - dot(y, n1);
            float slack = min(e, 0.0);
            for (int n = 0; n < 27; ++n) {
                if (n != best && n != k[0]) {
                    vec3 between = points[n] - m;
                    float c = (dist2[n] - best_d2) * 0.5 * inversesqrt(dot(between, between));
                    slack = min(slack, c - dot(y, normalize(between)) - e);
                }
            }
            if (slack > -1e-4) {
                snapped = x + y;
                result.edge = max(e, 0.0);
            }
        }
    }
    result.facet = vec4(0.0);  // the fragments rebuild them from the sites
    result.ridge = vec4(0.0);
    result.across_value = sites[1].w;
    return result;
}
#endif

#endif
