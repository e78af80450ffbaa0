// The crystal's fragment stage, in two qualities from one source:
// - EXACT_NOISE 0 (crystal.frag, the default): the noise from the vertex's candidate sites
//   (the nearest and those whose bisectors with it are nearest, voronoi_candidates): exact
//   wherever the fragment's nearest site and its two nearest bisectors are among them, which
//   holds across a triangle a dozen pixels wide but in rare corners where many cells meet.
// - EXACT_NOISE 1 (crystal_reference.frag, `--quality reference`): the original's approach,
//   the full 27 + 27 cell noise in every fragment.
// Both find the fragment's facet (facets.glsl: the nearest site and its nearest bisector), the facet beyond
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
//   picture are where the exact surface puts them, whatever the triangles' size. Where the
//   nearest crease is a ridge whose far facet faces away (an occluding contour), the fragment
//   does not blend across it: it covers the samples on its side of the exact ridge (the sample
//   mask), and the surface behind, drawn by its own triangles, covers the others.
// What to show and how to colour are specialisation constants (spec_constants.glsl).
#include "push_constants.glsl"
#include "crystal_varyings.glsl"
#include "voronoi.glsl"
#include "color.glsl"
#include "lighting.glsl"
#include "output.glsl"

#include "facets.glsl"

// One facet's colour in linear light (alpha separate), seen along V with normal N, where its
// edge distance is `e` and its cell's random value `cell_value`.
vec4 shade_facet(vec3 N, vec3 V, float e, float cell_value, vec3 surface) {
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

#if !EXACT_NOISE
// Whether the facet `plane` (its edge distance e) faces away from the viewer at sphere point u:
// the gradient of |p| - 1 - D e(k p / |p|) there, against V.
bool facet_faces_away(vec4 plane, float e, vec3 u, vec3 V) {
    return dot(surface_gradient(plane.xyz, u, 1.0 + pc.displacement * e), V) < 0.0;
}

// The samples of the fragment's pixel (Vulkan's standard 4-sample locations) on the near side
// of a crease `to_crease` pixels away with screen gradient `gradient`, among those the
// triangle covers.
int contour_mask(float to_crease, vec2 gradient) {
    const vec2 offsets[4] = vec2[4](vec2(-0.125, -0.375), vec2(0.375, -0.125),
                                    vec2(-0.375, 0.125), vec2(0.125, 0.375));
    vec2 unit = gradient * inversesqrt(max(dot(gradient, gradient), 1e-30));
    int mask = 0;
    for (int i = 0; i < 4; ++i) {
        mask |= to_crease + dot(unit, offsets[i]) > 0.0 ? 1 << i : 0;
    }
    return mask & gl_SampleMaskIn[0];
}
#endif

// The fragment's colour in linear light (premultiplied by nothing; alpha separate).
vec4 crystal_color() {
#if !EXACT_NOISE
    gl_SampleMask[0] = gl_SampleMaskIn[0];  // what the triangle covers, but at a contour
#endif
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
    Surroundings s;
    q = refine_onto_surface(v_position, 4.0 * pixel, s);
    sphere_point = normalize(q);
    x = sphere_point * pc.cell_density;
#else
    Voronoi noise = voronoi(x, pc.seed);
    Surroundings s = Surroundings(noise.facet + vec4(0.0, 0.0, 0.0, read_candidates()),
                                  noise.ridge, noise.value, noise.across_value);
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
#if !EXACT_NOISE
    if (SAMPLES == 4u && gl_FrontFacing && ridge_nearer && coverage < 1.0
        && facet_faces_away(s.ridge, e_ridge, sphere_point, V)) {
        // An occluding contour: the facet beyond the ridge faces away, so what the pixel shows
        // beyond it is another part of the surface, drawn by its own triangles (the back
        // faces, seen through the front ones, blend across their creases as before). This facet
        // covers only the samples on its side of the exact ridge (whatever the triangle's
        // chord covers), and those behind fill the rest.
        gl_SampleMask[0] = contour_mask(to_ridge, vec2(dot(ridge_step, dx), dot(ridge_step, dy)));
        coverage = 1.0;
    }
#endif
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
