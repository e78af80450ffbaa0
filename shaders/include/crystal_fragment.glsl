// The crystal's fragment stage, in two qualities from one source:
// - EXACT_NOISE 0 (crystal.frag, the default): the edge distance is recomputed exactly from the
//   three bisector planes the vertex found nearest (three dot products); only fragments beyond
//   one of them (in a neighbouring cell) search the vertex's four candidate cells.
// - EXACT_NOISE 1 (crystal_reference.frag, `--quality reference`): the original's approach,
//   the full 27 + 27 cell noise in every fragment.
// Both take normals from the derivatives of the exact surface at the fragment.
#include "push_constants.glsl"
#include "crystal_varyings.glsl"
#include "voronoi.glsl"
#include "color.glsl"
#include "lighting.glsl"
layout(location = 0) out vec4 out_color;

void main() {
    vec3 sphere_point = normalize(v_sphere);
    vec3 x = sphere_point * pc.cell_density;
    uint view = pc_view();
    uint mode = pc_color_mode();

    if (view == VIEW_NOISE) {
        // Figure 2a: grey = F1 (brighter = farther from a site). Written so that the stored
        // sRGB byte is round(255 * F1).
        float f1 = voronoi_nearest(x, pc.seed).f1;
        out_color = vec4(srgb_to_linear(vec3(clamp(f1, 0.0, 1.0))), 1.0);
        return;
    }

#if EXACT_NOISE
    Voronoi noise = voronoi(x, pc.seed);
    // The candidates go unused here; reading them at no cost keeps the stage interface whole
    // (no unconsumed outputs on devices without maintenance4).
    float keep = min(abs(float(v_cell.x)) + float(v_neighbours), 0.0)
        + min(abs(v_plane0.x) + abs(v_plane1.x) + abs(v_plane2.x), 0.0);
    float edge = noise.edge + keep;
    float cell_value = noise.value;
#else
    vec3 local = x - vec3(v_cell);
    float edge = min(min(v_plane0.w - dot(local, v_plane0.xyz),
                         v_plane1.w - dot(local, v_plane1.xyz)),
                     v_plane2.w - dot(local, v_plane2.xyz));
    float cell_value = v_light_value.w;
    if (edge < 0.0) {
        // Beyond a bisector: a neighbouring cell is nearer here.
        Voronoi noise = voronoi_from_candidates(x, pc.seed, v_cell, v_neighbours);
        edge = noise.edge;
        cell_value = noise.value;
    }
#endif
    vec3 surface = sphere_point * (1.0 + pc.displacement * edge);

    // Facet normal from fine screen-space derivatives. In Vulkan's y-down framebuffer
    // cross(dFdy, dFdx) points towards the viewer; back faces get it flipped so that N always
    // points out of the surface.
    vec3 n = cross(dFdyFine(surface), dFdxFine(surface));
    float len = length(n);
    vec3 V = normalize(pc.camera_pos - v_object);
    vec3 N = len > 1e-20 ? n / len : V;
    if (!gl_FrontFacing) {
        N = -N;
    }

    if (view == VIEW_NORMALS) {
        out_color = vec4(srgb_to_linear(N * 0.5 + 0.5), 1.0);
        return;
    }
    if (view == VIEW_WIREFRAME) {
        out_color = vec4(v_main_color, 1.0);
        return;
    }

    vec2 blend_transparency = unpackUnorm2x16(pc.blend_transparency);
    vec2 power_translucency = unpackHalf2x16(pc.power_translucency);
    float color_blend = blend_transparency.x;
    float transparency = blend_transparency.y;

    Material m;
    m.specular_color = v_specular_color;
    if (mode == COLOR_MODE_NOISE) {
        // The report's text: brighter where the noise is larger (edge distance 0.5 = full).
        m.albedo = mix(v_base_color, v_main_color, color_blend * clamp(2.0 * edge, 0.0, 1.0));
    } else if (mode == COLOR_MODE_CELLS) {
        // A random colour per Voronoi cell; the highlights take the cell colour too.
        vec3 cell_color = hue_color(cell_value, 0.7, 0.95);
        m.albedo = mix(v_base_color, cell_color, color_blend);
        m.specular_color = mix(m.specular_color, cell_color, color_blend);
    } else {
        // The original code: a constant blend.
        m.albedo = mix(v_base_color, v_main_color, color_blend);
    }
    m.specular_power = power_translucency.x;
    m.translucency = power_translucency.y;
    m.edge = edge;

    Light l;
    l.dir = v_light_value.xyz;
    l.color = v_light_color;
    l.ambient = v_ambient_color;

    vec3 rgb = shade_crystal(m, l, N, V);
    float alpha = clamp(1.0 - edge * transparency, 0.0, 1.0);
    out_color = vec4(rgb, alpha);
}
