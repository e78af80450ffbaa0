// Where a crystal fragment is among the facets of the exact surface: the facet, the ridge and
// the valley around it (from the vertex's candidate sites, or the full noise with
// EXACT_NOISE), the step from the triangle onto the exact surface along the view ray, the
// facet's normal from screen-space derivatives, the distance in pixels to the nearest crease,
// and the samples on the near side of an occluding ridge. Mirrored on the CPU by
// `src/core/mesh.rs` (the exact surface cut along its creases), which `tests/exact_geometry.rs`
// and `tests/quality.rs` compare the renders with. Included by crystal_fragment.glsl, which
// defines EXACT_NOISE and GEM.
#ifndef FACETS_GLSL
#define FACETS_GLSL

#include "push_constants.glsl"
#include "crystal_varyings.glsl"
#include "voronoi.glsl"

// Where a fragment is among the facets. Planes as in voronoi.glsl:
// w - dot(x, xyz) is the signed distance, positive on the nearest site's side.
struct Surroundings {
    vec4 facet;          // the fragment's facet: its edge distance is this plane's distance
    vec4 ridge;          // the site's second nearest bisector (the facet beyond the ridge)
    float value;         // the fragment's cell's random value
    float across_value;  // the random value of the cell beyond the facet's bisector
};

float plane_distance(vec4 plane, vec3 x) {
    return plane.w - dot(x, plane.xyz);
}

// Out of the surface of the facet whose bisector normal is n, at sphere point u where the
// surface's radius is r: the gradient of |p| - 1 - D e(k p / |p|), not normalised.
vec3 surface_gradient(vec3 n, vec3 u, float r) {
    return u + (pc.displacement * pc.cell_density / r) * (n - dot(n, u) * u);
}

#if !EXACT_NOISE
// The nearest of the vertex's candidate sites to x, and every candidate's squared distance.
vec4 nearest_candidate(vec3 x, out float d2[CANDIDATE_SITES], out int nearest) {
    vec4 site = v_sites[0];
    nearest = 0;
    float best = 1e30;
    for (int i = 0; i < CANDIDATE_SITES; ++i) {
        vec3 to = v_sites[i].xyz - x;
        d2[i] = dot(to, to);
        if (d2[i] < best) {
            best = d2[i];
            site = v_sites[i];
            nearest = i;
        }
    }
    return site;
}

// The facet, ridge and cells at x among the vertex's candidate sites, as voronoi() finds them
// among all 27 cells: the nearest site, its nearest bisector (the facet; the cell beyond it)
// and the second nearest (the ridge). The distance from x to the bisector of the nearest site
// m and another q is (|q - x|^2 - |m - x|^2) / (2 |q - m|).
Surroundings surroundings(vec3 x) {
    float d2[CANDIDATE_SITES];
    int nearest;
    vec4 m = nearest_candidate(x, d2, nearest);
    float e0 = 1e30, e1 = 1e30;
    vec4 facet = vec4(0.0, 0.0, 1.0, 1e30), ridge = facet;
    float across = m.w;
    for (int i = 0; i < CANDIDATE_SITES; ++i) {
        vec3 between = v_sites[i].xyz - m.xyz;
        float inv = inversesqrt(max(dot(between, between), 1e-30));
        float e = i == nearest ? 1e30 : (d2[i] - d2[nearest]) * 0.5 * inv;
        vec4 plane = vec4(between * inv, 0.0);
        plane.w = e + dot(x, plane.xyz);
        if (e < e1) {
            if (e < e0) {
                ridge = facet;
                e1 = e0;
                facet = plane;
                e0 = e;
                across = v_sites[i].w;
            } else {
                ridge = plane;
                e1 = e;
            }
        }
    }
    return Surroundings(facet, ridge, m.w, across);
}

// The facet plane alone at x (what surroundings() finds first, for less).
vec4 candidate_facet(vec3 x) {
    float d2[CANDIDATE_SITES];
    int nearest;
    vec4 m = nearest_candidate(x, d2, nearest);
    float e0 = 1e30;
    vec3 normal = vec3(0.0, 0.0, 1.0);
    float inv0 = 1.0;
    for (int i = 0; i < CANDIDATE_SITES; ++i) {
        vec3 between = v_sites[i].xyz - m.xyz;
        float inv = inversesqrt(max(dot(between, between), 1e-30));
        float e = i == nearest ? 1e30 : (d2[i] - d2[nearest]) * 0.5 * inv;
        if (e < e0) {
            e0 = e;
            normal = between;
            inv0 = inv;
        }
    }
    normal *= inv0;
    return vec4(normal, e0 + dot(x, normal));
}

// One Newton step along the view ray q = C + t d towards the surface of the facet `plane`:
// g(t) = |q| - 1 - D e(k q / |q|) with e = w - dot(k q / |q|, n); the new t.
float newton_step(vec3 C, vec3 d, float t, vec4 plane) {
    float D = pc.displacement;
    float k = pc.cell_density;
    vec3 q = C + t * d;
    float rho = length(q);
    vec3 n = plane.xyz;
    float qn = dot(q, n);
    float qd = dot(q, d);
    float g = rho - 1.0 - D * (plane.w - k * qn / rho);
    float slope = qd / rho + D * k * (dot(d, n) / rho - qn * qd / (rho * rho * rho));
    return abs(slope) > 1e-4 ? t - g / slope : t;
}

// Where the view ray through p (a point of the triangle, object space) meets the exact
// surface, and the fragment's surroundings there: one Newton step from p on the surface of the
// facet p lies on, at most `reach` object units, then the facet at the point reached. The hit
// is kept only where that facet faces the camera as the triangle does: where the ray passes
// beside the surface (beyond a ridge at a contour) the triangle's point and its facet stay.
// Measured against the exact surface (seed, 512x512, tessellated): judging the facing by the
// facet found at the hit rather than by the one stepped on took the wrong-facet share from
// 1.62 to 1.40 %; further steps where the facet changed cost 25 to 30 % of the frame and
// gained little (one more made it worse: the point then alternates across ridges).
vec3 refine_onto_surface(vec3 p, float reach, out Surroundings s) {
    vec3 C = pc.camera_pos;
    vec3 d = p - C;
    float t0 = length(d);
    d /= t0;
    float k = pc.cell_density;
    vec4 plane = candidate_facet(p * (k / length(p)));
    float t = clamp(newton_step(C, d, t0, plane), t0 - reach, t0 + reach);
    vec3 q = C + t * d;
    // The facet at the hit alone decides (candidate_facet finds the facet surroundings()
    // would), and the surroundings are found once, at the point kept: on lavapipe both sides
    // of a branch run, so two surroundings() would cost both.
    vec3 outward = surface_gradient(candidate_facet(q * (k / length(q))).xyz, normalize(q),
                                    length(q));
    bool faces = (dot(outward, d) < 0.0) == gl_FrontFacing;
    vec3 kept = faces && abs(t - t0) < reach ? q : p;
    s = surroundings(kept * (k / length(kept)));
    return kept;
}
#endif

// The screen derivatives of the noise position x = k q / |q| for a point q of the surface of
// the facet `plane` (w - dot(x, n)), seen along the view ray d from the camera. They come from
// the screen derivatives of the ray's direction, which depend on the pixel alone and are smooth
// and well conditioned whatever the triangle's shape (a triangle's own interpolated position
// is not, on a sliver along a crease: the plane through three nearly collinear corners is
// anyone's). The neighbouring pixel's point moves by t dd across the rays and slides along its
// ray so as to stay in the facet's tangent plane at q: the gradient of
// |q| - 1 - D e(k q / |q|), u + (D k / |q|) (n - (n.u) u), is orthogonal to the move.
void noise_derivatives(vec3 q, vec3 ray_dx, vec3 ray_dy, vec4 plane, out vec3 dx, out vec3 dy) {
    vec3 to_q = q - pc.camera_pos;
    float t = length(to_q);
    vec3 d = to_q / t;
    float rho = length(q);
    vec3 u = q / rho;
    vec3 n = plane.xyz;
    vec3 g = surface_gradient(n, u, rho);
    float gd = dot(g, d);
    // Grazing: the tangent plane holds the ray; keep the step finite (and its sign).
    gd = abs(gd) < 1e-4 ? (gd < 0.0 ? -1e-4 : 1e-4) : gd;
    vec3 qx = t * (ray_dx - d * (dot(g, ray_dx) / gd));
    vec3 qy = t * (ray_dy - d * (dot(g, ray_dy) / gd));
    float scale = pc.cell_density / rho;
    dx = scale * (qx - u * dot(u, qx));
    dy = scale * (qy - u * dot(u, qy));
}

// Signed distance in pixels from the fragment to where a function that is linear in x, of value
// f and screen derivatives (fx, fy), is 0: the pixel's coverage ramps from 0 to 1 across one
// pixel of it (a box filter's ramp for a crease along a pixel row or column; measured against
// supersampled renders, the Euclidean distance beats the box's exact |fx| + |fy| width).
float crease_pixels(float f, float fx, float fy) {
    return f * inversesqrt(max(fx * fx + fy * fy, 1e-30));
}

// The unit normal of the facet whose edge distance is `plane`'s, at sphere point u: the
// surface u * (1 + D * e(u)) differentiated along the screen derivatives dx, dy of the noise
// position x = k u (which scales the tangents by k and leaves the normal's direction alone):
// with e = w - dot(x, n), k dS = (1 + D e) dx - D k (n . dx) u. In Vulkan's y-down framebuffer
// cross(dS/dy, dS/dx) points towards the viewer; back faces get it flipped so that N always
// points out of the surface.
vec3 facet_normal(vec4 plane, float e, vec3 u, vec3 dx, vec3 dy, vec3 V) {
    float h = 1.0 + pc.displacement * e;
    float lift = pc.displacement * pc.cell_density;
    vec3 tx = h * dx - (lift * dot(plane.xyz, dx)) * u;
    vec3 ty = h * dy - (lift * dot(plane.xyz, dy)) * u;
    vec3 n = cross(ty, tx);
    float len2 = dot(n, n);
    vec3 N = len2 > 1e-30 ? n * inversesqrt(len2) : V;
    // Out of the surface: along the gradient of |p| - 1 - D e(k p / |p|) at p = h u (the
    // triangle's facing is no guide where snapping folded a sliver over).
    return dot(N, surface_gradient(plane.xyz, u, h)) < 0.0 ? -N : N;
}

#endif
