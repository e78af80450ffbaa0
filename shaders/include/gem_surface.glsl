// A ray inside the crystal meeting its exact surface (`1 + D e(u)`, not the triangles): the
// facets' exits within each lattice cube of the noise, by Newton's method, cube after cube.
// Mirrored once on the CPU by `src/core/optics.rs` (`Shape`, `ExactSurface`: sphere tracing of
// the exact field, which the tests compare it with).
#ifndef GEM_SURFACE_GLSL
#define GEM_SURFACE_GLSL

#include "push_constants.glsl"
#include "hash.glsl"

// The outward unit normal of the facet `facet` at surface point q: the field's gradient.
vec3 gem_normal(vec3 q, vec4 facet) {
    float rho = length(q);
    vec3 u = q / rho;
    vec3 n = facet.xyz;
    return normalize(u + (pc.displacement * pc.cell_density / rho) * (n - dot(n, u) * u));
}

// A facet's surface along the ray: g(s) = |q| - 1 - D (w - k q.n / |q|), q = o + s d, and
// its slope dg/ds.
vec2 facet_g(vec4 plane, vec3 o, vec3 d, float s) {
    float D = pc.displacement;
    float k = pc.cell_density;
    vec3 q = o + s * d;
    float rho = length(q);
    float qn = dot(q, plane.xyz);
    float qd = dot(q, d);
    return vec2(rho - 1.0 - D * (plane.w - k * qn / rho),
                qd / rho + D * k * (dot(d, plane.xyz) / rho - qn * qd / (rho * rho * rho)));
}

// Where a facet's surface is crossed from inside to outside after t, by t_max: Newton's
// method from t where the ray heads out of the facet, else from t_max (a facet's solid is
// bounded and star-shaped, so a ray from inside always leaves it, on the far side if not
// ahead). The first step's estimate is refined only where it could beat `best` (the facets
// are nearly flat, so one step lands close). t_max + 1 where no such crossing is found.
float facet_exit(vec4 plane, vec3 o, vec3 d, float t, float t_max, float best) {
    vec2 g = facet_g(plane, o, d, t);
    float s = g.y > 0.0 ? t : t_max;
    if (g.y <= 0.0) {
        g = facet_g(plane, o, d, s);
    }
    s = abs(g.y) > 1e-6 ? clamp(s - g.x / g.y, t, t_max) : s;
    if (s > best + 0.05) {
        return t_max + 1.0;
    }
    for (int i = 0; i < 3; ++i) {
        g = facet_g(plane, o, d, s);
        s = abs(g.y) > 1e-6 ? clamp(s - g.x / g.y, t, t_max) : s;
    }
    g = facet_g(plane, o, d, s);
    return abs(g.x) < 1e-4 && g.y > 0.0 && s > t + 1e-5 ? s : t_max + 1.0;
}

// Where x = k q / |q| (q = o + s d, s > t) first leaves the lattice cube [base, base + 1]^3:
// x_i = c where k q_i = c |q|, a quadratic in s once squared (keeping the roots of the right
// sign). Within the cube the 27 cells around it, and so the nearest site's bisectors, are the
// same as the noise finds at any of its points.
float cube_exit(vec3 o, vec3 d, float t, vec3 base, float t_max) {
    float k = pc.cell_density;
    float limit = t_max;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 2; ++j) {
            float c = base[i] + float(j);
            float a = k * k * d[i] * d[i] - c * c;
            float b = 2.0 * (k * k * o[i] * d[i] - c * c * dot(o, d));
            float cc = k * k * o[i] * o[i] - c * c * dot(o, o);
            float disc = b * b - 4.0 * a * cc;
            if (disc < 0.0 || abs(a) < 1e-12) {
                continue;
            }
            float root = sqrt(disc);
            for (int r = 0; r < 2; ++r) {
                float s = (-b + (r == 0 ? -root : root)) / (2.0 * a);
                if (s > t + 1e-6 && s < limit && k * (o[i] + s * d[i]) * c >= 0.0) {
                    limit = s;
                }
            }
        }
    }
    return limit;
}

// The most lattice cubes or spikes one inner segment may pass (a segment that has not met the
// surface by then ends where it is, as one that leaves the bounding sphere does).
const int GEM_SEGMENT_STEPS = 16;

// The index of the site of `sites` nearest to x.
int nearest_of(vec3 sites[27], vec3 x) {
    int best = 0;
    float d2 = 1e30;
    for (int c = 0; c < 27; ++c) {
        vec3 v = sites[c] - x;
        float e = dot(v, v);
        if (e < d2) {
            d2 = e;
            best = c;
        }
    }
    return best;
}

// The bisector plane between sites a (the nearest) and b, in noise space: xyz the unit normal
// pointing away from a, w such that w - dot(x, xyz) is the signed distance from x.
vec4 bisector(vec3 a, vec3 b) {
    vec3 n = normalize(b - a);
    return vec4(n, dot(0.5 * (a + b), n));
}

// The exact field |q| - 1 - D e at q (noise position x = k q / |q|) from the 27 sites of x's
// lattice cube, nearest site index m: the edge distance is the smallest of m's bisectors'
// distances, and `facet` that bisector.
float sites_field(vec3 sites[27], int m, vec3 q, vec3 x, out vec4 facet) {
    float e = 1e30;
    facet = vec4(0.0, 0.0, 1.0, 0.0);
    for (int c = 0; c < 27; ++c) {
        if (c != m) {
            vec4 plane = bisector(sites[m], sites[c]);
            float dist = plane.w - dot(x, plane.xyz);
            if (dist < e) {
                e = dist;
                facet = plane;
            }
        }
    }
    return length(q) - 1.0 - pc.displacement * max(e, 0.0);
}

// Where the ray from inside point o along unit d first meets the exact surface: (t, normal).
// Inside the unit sphere everything is inside: the ray skips across it. Within a lattice cube
// of the noise the 27 sites around it are the ones the noise reads at any of its points, and
// the crystal around the nearest site is the intersection of that site's facet solids (the
// radius is 1 + D min_j d_j): the ray leaves it at the nearest of its facets' exits
// (facet_exit, for the site's 26 bisectors). That exit is taken if it comes before the cube's
// edge with the same site still the nearest; else the search goes on from there (the ray passed
// into another spike's domain, or into the next cube), or, where the field there is outside
// (the ray left through a domain the cube's planes did not cover), the crossing is taken on
// the secant of the field between the step's two ends.
bool gem_leave(vec3 o, vec3 d, out float t_hit, out vec3 normal) {
    float k = pc.cell_density;
    float bound = (1.0 + pc.displacement) * 1.001 + 1e-3;
    float b = dot(o, d);
    float t_max = -b + sqrt(max(b * b - (dot(o, o) - bound * bound), 0.0));
    float t = 1e-4;
    float f = -1.0;  // the field at t (negative: inside)
    t_hit = t_max;
    normal = d;
    // lavapipe runs both sides of every branch and every loop at least once: the loop below
    // does the same work whatever happens, and the rare cases take no extra noise.
    vec3 sites[27];
    for (int step = 0; step < GEM_SEGMENT_STEPS; ++step) {
        vec3 q = o + t * d;
        float rho = length(q);
        if (rho < 1.0 - 1e-4) {
            // Within the unit sphere all is inside (the radius is 1 + D e, e >= 0): on to where
            // the ray leaves it.
            float bq = dot(q, d);
            t += -bq + sqrt(max(bq * bq - (rho * rho - 1.0), 0.0));
            continue;
        }
        vec3 x = q * (k / rho);
        vec3 base = floor(x);
        ivec3 cell = ivec3(base);
        for (int c = 0; c < 27; ++c) {
            ivec3 offset = ivec3(c % 3, (c / 3) % 3, c / 9) - 1;
            sites[c] = base + vec3(offset) + hash_to_unit(cell_hash(cell + offset, pc.seed));
        }
        int m = nearest_of(sites, x);
        // The field where the step starts, from the sites.
        vec4 facet_t;
        f = sites_field(sites, m, q, x, facet_t);
        if (f >= 0.0) {
            if (step == 0) {
                // A contour pixel's point may lie off the exact surface, outside: nothing to
                // meet from there.
                return false;
            }
            // On the surface already (after crossing the unit sphere into a valley, or a
            // crystal without displacement): the exit is here.
            t_hit = t;
            normal = gem_normal(q, facet_t);
            return true;
        }
        float limit = cube_exit(o, d, t, base, t_max);
        float best = limit;
        vec4 best_plane = vec4(0.0, 0.0, 1.0, 0.0);
        for (int c = 0; c < 27; ++c) {
            if (c == m) {
                continue;
            }
            vec4 plane = bisector(sites[m], sites[c]);
            float s = facet_exit(plane, o, d, t, t_max, best);
            if (s < best) {
                best = s;
                best_plane = plane;
            }
        }
        vec3 qb = o + best * d;
        vec3 xb = qb * (k / length(qb));
        int mb = nearest_of(sites, xb);
        if (best < limit && mb == m) {
            // On a facet of the nearest site, inside the cube: the exit.
            t_hit = best;
            normal = gem_normal(qb, best_plane);
            return true;
        }
        // The field there, from the same sites (the cube's, up to its boundary).
        vec4 facet_b;
        float fb = sites_field(sites, mb, qb, xb, facet_b);
        if (fb < 0.0) {
            t = best + 1e-5;
            f = fb;
            continue;
        }
        // Outside there: the ray left through a domain the planes above did not cover, within
        // (t, best]: the secant of the field between the two ends, on the facet found at best.
        t_hit = t + (best - t) * (-f / max(fb - f, 1e-9));
        normal = gem_normal(o + t_hit * d, facet_b);
        return true;
    }
    return false;
}

#endif
