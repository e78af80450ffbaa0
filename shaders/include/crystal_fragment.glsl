// The crystal's fragment stage, in two qualities from one source:
// - EXACT_NOISE 0 (crystal.frag, the default): the edge distance is recomputed from the six
//   bisector planes between the vertex's four candidate sites (six dot products, no branch):
//   exact wherever the fragment's nearest site and nearest bisector are among the candidates,
//   which holds across a triangle a few pixels wide except in rare corners where more cells
//   meet.
// - EXACT_NOISE 1 (crystal_reference.frag, `--quality reference`): the original's approach,
//   the full 27 + 27 cell noise in every fragment.
// Both find the fragment's facet (the nearest site and its nearest bisector) where the
// triangle covers the pixel. The vertices snapped onto the ridges and valleys
// (crystal_varyings.glsl), so a triangle lies on one facet and the creases are triangle edges,
// which MSAA antialiases as it does the silhouette. Normals are the design's dFdx/dFdy normals,
// taken from the fragment's own facet: the screen derivatives of the input position, pushed
// through the surface function of that facet alone (chain rule), so a quad straddling a crease
// never mixes two facets.
// What to show and how to colour are specialisation constants (spec_constants.glsl).
#include "push_constants.glsl"
#include "crystal_varyings.glsl"
#include "voronoi.glsl"
#include "color.glsl"
#include "lighting.glsl"
#include "output.glsl"

// A fragment's facet. Planes as in voronoi.glsl: w - dot(x, xyz) is the signed distance,
// positive on the nearest site's side.
struct Surroundings {
    vec4 facet;   // the fragment's facet: its edge distance is this plane's distance
    float value;  // the fragment's cell's random value
};

float plane_distance(vec4 plane, vec3 x) {
    return plane.w - dot(x, plane.xyz);
}

#if !EXACT_NOISE
// The plane of the three at the smallest distance.
vec4 nearest_plane(vec4 a, float da, vec4 b, float db, vec4 c, float dc) {
    return da <= db && da <= dc ? a : (db <= dc ? b : c);
}

// The six bisector planes between the vertex's four candidate sites: for each candidate, the
// smallest distance to its three bisectors is >= 0 only for the nearest one, so the nearest
// site is the candidate with the largest minimum, and its nearest bisector is the facet
// (turned to point away from it).
Surroundings surroundings(vec3 x) {
    float d01 = plane_distance(v_plane01, x);
    float d02 = plane_distance(v_plane02, x);
    float d03 = plane_distance(v_plane03, x);
    float d12 = plane_distance(v_plane12, x);
    float d13 = plane_distance(v_plane13, x);
    float d23 = plane_distance(v_plane23, x);
    vec4 minima = vec4(min(min(d01, d02), d03), min(min(-d01, d12), d13),
                       min(min(-d02, -d12), d23), min(min(-d03, -d13), -d23));
    float best = max(max(minima.x, minima.y), max(minima.z, minima.w));
    if (minima.x == best) {
        return Surroundings(nearest_plane(v_plane01, d01, v_plane02, d02, v_plane03, d03),
                            v_values.x);
    }
    if (minima.y == best) {
        return Surroundings(nearest_plane(-v_plane01, -d01, v_plane12, d12, v_plane13, d13),
                            v_values.y);
    }
    if (minima.z == best) {
        return Surroundings(nearest_plane(-v_plane02, -d02, -v_plane12, -d12, v_plane23, d23),
                            v_values.z);
    }
    return Surroundings(nearest_plane(-v_plane03, -d03, -v_plane13, -d13, -v_plane23, -d23),
                        v_values.w);
}
#endif

// The screen derivatives of the noise position x = normalize(v) * cell density, from those of
// the interpolated input v (exact: v is affine over the triangle, whatever the facets).
void noise_derivatives(vec3 v, vec3 u, out vec3 dx, out vec3 dy) {
    float scale = pc.cell_density * inversesqrt(dot(v, v));
    vec3 dv_x = dFdxFine(v);
    vec3 dv_y = dFdyFine(v);
    dx = scale * (dv_x - u * dot(u, dv_x));
    dy = scale * (dv_y - u * dot(u, dv_y));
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
    return gl_FrontFacing ? N : -N;
}

// One facet's colour in linear light (alpha separate), seen along V with normal N, where its
// edge distance is `e` and its cell's random value `cell_value`.
vec4 shade_facet(vec3 N, vec3 V, float e, float cell_value) {
    if (VIEW == VIEW_NORMALS) {
        return vec4(srgb_to_linear(N * 0.5 + 0.5), 1.0);
    }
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

    // The facet is found where the triangle covers the pixel (v_facet_point, at the centroid
    // of the covered samples): the triangle's own facet, since the vertices snapped onto the
    // creases. The derivatives come from the pixel centre's v_position, which is affine over
    // the triangle.
    vec3 facet_point = normalize(v_facet_point);
    vec3 xf = facet_point * pc.cell_density;
#if EXACT_NOISE
    Voronoi noise = voronoi(xf, pc.seed);
    Surroundings s = Surroundings(noise.facet + vec4(0.0, 0.0, 0.0, read_candidates()),
                                  noise.value);
#else
    Surroundings s = surroundings(xf);
#endif
    vec3 dx, dy;
    noise_derivatives(v_position, sphere_point, dx, dy);

    float e = max(plane_distance(s.facet, xf), 0.0);
    vec3 surface = facet_point * (1.0 + pc.displacement * e);
    vec3 V = normalize(pc.camera_pos - surface);
    return shade_facet(facet_normal(s.facet, e, facet_point, dx, dy, V), V, e, s.value);
}

void main() {
    write_output(crystal_color());
}
