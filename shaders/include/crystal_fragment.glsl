// The crystal's fragment stage, in two qualities from one source:
// - EXACT_NOISE 0 (crystal.frag, the default): the edge distance is recomputed from the six
//   bisector planes between the vertex's four candidate sites (six dot products, no branch):
//   exact wherever the fragment's nearest site and nearest bisector are among the candidates,
//   which holds across a triangle a few pixels wide except in rare corners where more cells
//   meet.
// - EXACT_NOISE 1 (crystal_reference.frag, `--quality reference`): the original's approach,
//   the full 27 + 27 cell noise in every fragment.
// Both find the fragment's facet (the nearest site and its nearest bisector), the facet beyond
// the nearest ridge (the site's second nearest bisector) and the one beyond the valley (the
// neighbouring cell's side of the same bisector), then:
// - normals: the design's dFdx/dFdy normals, taken from the fragment's own facet: the screen
//   derivatives of the input position, pushed through the surface function of that facet alone
//   (chain rule). A quad straddling a ridge no longer mixes two facets' positions.
// - antialiasing: the fragment measures its distance in pixels to the nearest crease (the
//   crease's linear function over its screen gradient), shades the facet beyond it too and
//   blends the two by the pixel's coverage (a ramp one pixel wide). Both triangles beside a
//   crease give a pixel on it the same colour, so MSAA keeps that blend.
// - exact creases (the default): the vertices snapped onto the ridges and valleys
//   (crystal_varyings.glsl), but a triangle is still a chord of its facet and of the creases'
//   curves between its corners. The fragment first follows its view ray from the triangle onto
//   the exact surface (refine_onto_surface) and finds its facet there, so the creases in the
//   picture are where the exact surface puts them, whatever the triangles' size.
// - GEM 1 (crystal_gem.frag, `optics = "gem"`): the same facets, creases and normals, each
//   facet lit by the gem optics (gem.glsl) instead of the report's model: opaque, what refracts
//   through the crystal coming back from the environment.
// What to show and how to colour are specialisation constants (spec_constants.glsl).
#ifndef GEM
#define GEM 0
#endif
#include "push_constants.glsl"
#include "crystal_varyings.glsl"
#include "voronoi.glsl"
#include "color.glsl"
#include "lighting.glsl"
#include "output.glsl"
#if GEM
#include "gem.glsl"
#endif

// Where a fragment is among the facets (see the top of the file). Planes as in voronoi.glsl:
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

#if !EXACT_NOISE
// One of the four candidate sites' signed planes and the cell each leads to.
struct Side {
    float d;      // signed distance (positive on the candidate's side)
    vec4 plane;   // the plane, turned so that it points away from the candidate
    float value;  // the cell on the other side
};

void order(inout Side a, inout Side b) {
    if (b.d < a.d) {
        Side t = a;
        a = b;
        b = t;
    }
}

// The signed distances from x to the six bisector planes, each candidate's smallest distance
// to its three bisectors (turned to point away from it) and the largest of those.
struct CandidateDistances {
    float d01, d02, d03, d12, d13, d23;
    vec4 minima;
    float best;
};

CandidateDistances candidate_distances(vec3 x) {
    CandidateDistances c;
    c.d01 = plane_distance(v_plane01, x);
    c.d02 = plane_distance(v_plane02, x);
    c.d03 = plane_distance(v_plane03, x);
    c.d12 = plane_distance(v_plane12, x);
    c.d13 = plane_distance(v_plane13, x);
    c.d23 = plane_distance(v_plane23, x);
    c.minima = vec4(min(min(c.d01, c.d02), c.d03), min(min(-c.d01, c.d12), c.d13),
                    min(min(-c.d02, -c.d12), c.d23), min(min(-c.d03, -c.d13), -c.d23));
    c.best = max(max(c.minima.x, c.minima.y), max(c.minima.z, c.minima.w));
    return c;
}

// The six bisector planes between the vertex's four candidate sites: for each candidate, the
// smallest distance to its three bisectors is >= 0 only for the nearest one, so the nearest
// site is the candidate with the largest minimum, and its two nearest bisectors are the facet
// and the ridge.
Surroundings surroundings(vec3 x) {
    CandidateDistances c6 = candidate_distances(x);
    float d01 = c6.d01, d02 = c6.d02, d03 = c6.d03, d12 = c6.d12, d13 = c6.d13, d23 = c6.d23;
    vec4 minima = c6.minima;
    float best = c6.best;
    Side a, b, c;
    float value;
    if (minima.x == best) {
        a = Side(d01, v_plane01, v_values.y);
        b = Side(d02, v_plane02, v_values.z);
        c = Side(d03, v_plane03, v_values.w);
        value = v_values.x;
    } else if (minima.y == best) {
        a = Side(-d01, -v_plane01, v_values.x);
        b = Side(d12, v_plane12, v_values.z);
        c = Side(d13, v_plane13, v_values.w);
        value = v_values.y;
    } else if (minima.z == best) {
        a = Side(-d02, -v_plane02, v_values.x);
        b = Side(-d12, -v_plane12, v_values.y);
        c = Side(d23, v_plane23, v_values.w);
        value = v_values.z;
    } else {
        a = Side(-d03, -v_plane03, v_values.x);
        b = Side(-d13, -v_plane13, v_values.y);
        c = Side(-d23, -v_plane23, v_values.z);
        value = v_values.w;
    }
    // The nearest two of the three, in order.
    order(a, b);
    order(b, c);
    order(a, b);
    return Surroundings(a.plane, b.plane, value, a.value);
}
#endif

#if !EXACT_NOISE
// The plane of the three at the smallest distance.
vec4 nearest_plane(vec4 a, float da, vec4 b, float db, vec4 c, float dc) {
    return da <= db && da <= dc ? a : (db <= dc ? b : c);
}

// The facet plane alone at x (what surroundings() finds first, at a third of its cost): the
// candidate whose smallest distance to its three bisectors is largest, and that bisector.
vec4 candidate_facet(vec3 x) {
    CandidateDistances c6 = candidate_distances(x);
    float d01 = c6.d01, d02 = c6.d02, d03 = c6.d03, d12 = c6.d12, d13 = c6.d13, d23 = c6.d23;
    vec4 minima = c6.minima;
    float best = c6.best;
    vec4 p0 = nearest_plane(v_plane01, d01, v_plane02, d02, v_plane03, d03);
    vec4 p1 = nearest_plane(-v_plane01, -d01, v_plane12, d12, v_plane13, d13);
    vec4 p2 = nearest_plane(-v_plane02, -d02, -v_plane12, -d12, v_plane23, d23);
    vec4 p3 = nearest_plane(-v_plane03, -d03, -v_plane13, -d13, -v_plane23, -d23);
    return minima.x == best ? p0 : (minima.y == best ? p1 : (minima.z == best ? p2 : p3));
}

// Newton steps from the triangle onto the exact surface along the view ray: the chord lies
// within a fraction of a pixel of the surface, and one step reaches it to a small fraction of
// that (measured: a second step changes no pixel's facet).
const int REFINE_STEPS = 1;

// Where the view ray through p (a point of the triangle, object space) meets the exact
// surface: Newton's method on g(t) = |q| - 1 - D e(k q / |q|), q = C + t d, with e the edge
// distance of the facet the current point lies on. A step is limited to `reach` object units,
// and the hit is kept only where its facet faces the camera as the triangle does: where the
// ray passes beside the surface (beyond a ridge at a contour) the triangle's point stays.
vec3 refine_onto_surface(vec3 p, float reach) {
    vec3 C = pc.camera_pos;
    vec3 d = p - C;
    float t0 = length(d);
    d /= t0;
    float t = t0;
    float D = pc.displacement;
    float k = pc.cell_density;
    vec3 n = vec3(0.0);
    for (int i = 0; i < REFINE_STEPS; ++i) {
        vec3 q = C + t * d;
        float rho = length(q);
        vec4 plane = candidate_facet(q * (k / rho));
        n = plane.xyz;
        float qn = dot(q, n);
        float qd = dot(q, d);
        float g = rho - 1.0 - D * (plane.w - k * qn / rho);
        float slope = qd / rho + D * k * (dot(d, n) / rho - qn * qd / (rho * rho * rho));
        if (abs(slope) > 1e-4) {
            t = clamp(t - g / slope, t0 - reach, t0 + reach);
        }
    }
    vec3 q = C + t * d;
    vec3 u = normalize(q);
    vec3 outward = u + (D * k / length(q)) * (n - dot(n, u) * u);
    bool faces = (dot(outward, d) < 0.0) == gl_FrontFacing;
    return faces && abs(t - t0) < reach ? q : p;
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
    vec3 g = u + (pc.displacement * pc.cell_density / rho) * (n - dot(n, u) * u);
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
    vec3 outward = u + (lift / h) * (plane.xyz - dot(plane.xyz, u) * u);
    return dot(N, outward) < 0.0 ? -N : N;
}

// One facet's colour in linear light (alpha separate), seen along V with normal N, where its
// edge distance is `e` and its cell's random value `cell_value`.
vec4 shade_facet(vec3 N, vec3 V, float e, float cell_value, vec3 surface) {
    if (VIEW == VIEW_NORMALS) {
        return vec4(srgb_to_linear(N * 0.5 + 0.5), 1.0);
    }
#if GEM
    // The highlight: the light's colour scaled by the specular strength.
    vec3 light = v_light_color * unpackUnorm4x8(pc.specular_color).w;
    return vec4(gem_color(surface, -V, N, v_light_dir, light), 1.0);
#endif
    vec2 blend_transparency = unpackUnorm2x16(pc.blend_transparency);
    vec2 power_translucency = unpackHalf2x16(pc.power_translucency);
    float color_blend = blend_transparency.x;
    float transparency = blend_transparency.y;
    float edge = max(e, 0.0);

    Material m;
    m.specular_color = v_specular_color;
    if (COLOR_MODE == COLOR_MODE_NOISE) {
        // The report's text: brighter where the noise is larger (edge distance 0.5 = full).
        m.albedo = mix(v_base_color, v_albedo, color_blend * clamp(2.0 * edge, 0.0, 1.0));
    } else if (COLOR_MODE == COLOR_MODE_CELLS) {
        // A random colour per Voronoi cell; the highlights take the cell colour too.
        vec3 cell_color = hue_color(cell_value, 0.7, 0.95);
        m.albedo = mix(v_albedo, cell_color, color_blend);
        m.specular_color = mix(m.specular_color, cell_color, color_blend);
    } else {
        // The original code: a constant blend (mixed by the vertex stage).
        m.albedo = v_albedo;
    }
    m.specular_strength = unpackUnorm4x8(pc.specular_color).w;
    m.specular_power = power_translucency.x;
    m.translucency = power_translucency.y;
    m.edge = edge;

    Light l;
    l.dir = v_light_dir;
    l.color = v_light_color;
    l.ambient = v_ambient_color;

    return vec4(shade_crystal(m, l, N, V), clamp(1.0 - edge * transparency, 0.0, 1.0));
}

// The fragment's colour in linear light (premultiplied by nothing; alpha separate).
vec4 crystal_color() {
    vec3 sphere_point = normalize(v_position);
    vec3 x = sphere_point * pc.cell_density;

    if (VIEW == VIEW_NOISE) {
        // Figure 2a: grey = F1 (brighter = farther from a site). Written so that the stored
        // sRGB byte is round(255 * F1).
        float f1 = voronoi_nearest(x, pc.seed).f1;
        return vec4(srgb_to_linear(vec3(clamp(f1, 0.0, 1.0))), 1.0);
    }
    if (VIEW == VIEW_WIREFRAME) {
        return vec4(v_albedo, 1.0);
    }

    vec3 ray = normalize(v_position - pc.camera_pos);
    vec3 ray_dx = dFdxFine(ray);
    vec3 ray_dy = dFdyFine(ray);
    vec3 q = v_position;
#if !EXACT_NOISE
    // The fragment's point on the exact surface: at most a few pixels from the triangle.
    float pixel = length(dFdxFine(v_position)) + length(dFdyFine(v_position));
    q = refine_onto_surface(v_position, 4.0 * pixel);
    sphere_point = normalize(q);
    x = sphere_point * pc.cell_density;
#endif
#if EXACT_NOISE
    Voronoi noise = voronoi(x, pc.seed);
    Surroundings s = Surroundings(noise.facet + vec4(0.0, 0.0, 0.0, read_candidates()),
                                  noise.ridge, noise.value, noise.across_value);
#else
    Surroundings s = surroundings(x);
#endif
    vec3 dx, dy;
    noise_derivatives(q, ray_dx, ray_dy, s.facet, dx, dy);

    float e = max(plane_distance(s.facet, x), 0.0);
    float e_ridge = plane_distance(s.ridge, x);
    // The creases' linear functions and their screen derivatives (d/dx of w - dot(x, n) is
    // -dot(n, dx)): the ridge where the two bisectors' distances meet, the valley where the
    // facet's is 0.
    vec3 ridge_step = s.facet.xyz - s.ridge.xyz;
    float to_ridge = crease_pixels(e_ridge - e, dot(ridge_step, dx), dot(ridge_step, dy));
    float to_valley = crease_pixels(e, dot(s.facet.xyz, dx), dot(s.facet.xyz, dy));
    bool ridge_nearer = to_ridge < to_valley;
    float coverage = clamp(0.5 + min(to_ridge, to_valley), 0.0, 1.0);

    vec3 surface = sphere_point * (1.0 + pc.displacement * e);
    vec3 V = normalize(pc.camera_pos - surface);
    vec4 color =
        shade_facet(facet_normal(s.facet, e, sphere_point, dx, dy, V), V, e, s.value, surface);
    if (coverage < 1.0) {
        // The facet beyond the nearer crease: across the ridge the same cell's next facet,
        // across the valley the neighbouring cell's side of the same bisector.
        vec4 plane = ridge_nearer ? s.ridge : -s.facet;
        float e_beyond = ridge_nearer ? e_ridge : -e;
        float value = ridge_nearer ? s.value : s.across_value;
        vec4 beyond = shade_facet(facet_normal(plane, e_beyond, sphere_point, dx, dy, V), V,
                                  e_beyond, value, surface);
        if (VIEW == VIEW_NORMALS) {
            // Normals are data: blended as their encoded values (N * 0.5 + 0.5), as a
            // resolve or a box filter of the two parts would, not in linear light.
            return vec4(srgb_to_linear(mix(linear_to_srgb(beyond.rgb),
                                           linear_to_srgb(color.rgb), coverage)),
                        1.0);
        }
        // Blended as the two parts of the pixel would be: premultiplied, then divided back.
        float alpha = mix(beyond.a, color.a, coverage);
        color = vec4(mix(beyond.rgb * beyond.a, color.rgb * color.a, coverage) / max(alpha, 1e-6),
                     alpha);
    }
    return color;
}

void main() {
    write_output(crystal_color());
}
