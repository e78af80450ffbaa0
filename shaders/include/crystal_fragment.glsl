// The crystal's fragment stage, in two qualities from one source:
// - EXACT_NOISE 0 (crystal.frag, the default): the edge distance comes interpolated from the
//   vertices (where the geometry was displaced by it, so shading and shape agree); normals are
//   the derivatives of the interpolated surface. Only what needs per-fragment precision (the
//   cell colour in `cells` mode, the noise view) runs the nearest-point search, half of the
//   full noise.
// - EXACT_NOISE 1 (crystal_reference.frag, `--quality reference`): the original's approach,
//   the full noise per fragment, normals from the derivatives of the exact surface.
#include "push_constants.glsl"
#include "voronoi.glsl"
#include "color.glsl"
#include "lighting.glsl"
layout(location = 0) in vec3 in_object;
layout(location = 1) in vec3 in_sphere;
layout(location = 2) in float in_edge;
layout(location = 3) flat in ivec3 in_cell;
layout(location = 4) flat in uint in_neighbours;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 sphere_point = normalize(in_sphere);
    uint view = pc_view();
    uint mode = pc_color_mode();

    if (view == VIEW_NOISE) {
        // Figure 2a: grey = F1 (brighter = farther from a site). Written so that the stored
        // sRGB byte is round(255 * F1).
        float f1 = voronoi_nearest(sphere_point * pc.cell_density, pc.seed).f1
            + min(in_edge, 0.0) + min(float(in_cell.x) * 0.0, 0.0) + min(float(in_neighbours), 0.0);
        out_color = vec4(srgb_to_linear(vec3(clamp(f1, 0.0, 1.0))), 1.0);
        return;
    }

#if EXACT_NOISE
    Voronoi noise = voronoi(sphere_point * pc.cell_density, pc.seed);
    // in_edge >= 0: min() keeps the input consumed (the interface matches) at no cost.
    float edge = noise.edge + min(in_edge, 0.0) + min(float(in_neighbours), 0.0)
        + min(abs(float(in_cell.x)), 0.0);
    float cell_value = noise.value;
    vec3 surface = sphere_point * (1.0 + pc.displacement * edge);
#else
    // The edge distance recomputed from the vertex's four candidate cells: the exact crease
    // lines at a tenth of the search, and the exact cell colour across borders.
    Voronoi noise = voronoi_from_candidates(sphere_point * pc.cell_density, pc.seed, in_cell,
                                            in_neighbours);
    float edge = noise.edge + min(in_edge, 0.0);
    float cell_value = noise.value;
    vec3 surface = sphere_point * (1.0 + pc.displacement * edge);
#endif

    // Facet normal from fine screen-space derivatives. In Vulkan's y-down framebuffer
    // cross(dFdy, dFdx) points towards the viewer; back faces get it flipped so that N always
    // points out of the surface.
    vec3 n = cross(dFdyFine(surface), dFdxFine(surface));
    float len = length(n);
    vec3 V = normalize(pc.camera_pos - in_object);
    vec3 N = len > 1e-20 ? n / len : V;
    if (!gl_FrontFacing) {
        N = -N;
    }

    if (view == VIEW_NORMALS) {
        out_color = vec4(srgb_to_linear(N * 0.5 + 0.5), 1.0);
        return;
    }
    if (view == VIEW_WIREFRAME) {
        out_color = vec4(unpack_color(pc.main_color), 1.0);
        return;
    }

    vec2 blend_transparency = unpackUnorm2x16(pc.blend_transparency);
    vec2 power_translucency = unpackHalf2x16(pc.power_translucency);
    float color_blend = blend_transparency.x;
    float transparency = blend_transparency.y;

    vec3 main_color = unpack_color(pc.main_color);
    vec3 base_color = unpack_color(pc.base_color);
    Material m;
    m.specular_color = unpack_color(pc.specular_color);
    if (mode == COLOR_MODE_NOISE) {
        // The report's text: brighter where the noise is larger (edge distance 0.5 = full).
        m.albedo = mix(base_color, main_color, color_blend * clamp(2.0 * edge, 0.0, 1.0));
    } else if (mode == COLOR_MODE_CELLS) {
        // A random colour per Voronoi cell; the highlights take the cell colour too.
        vec3 cell_color = hue_color(cell_value, 0.7, 0.95);
        m.albedo = mix(base_color, cell_color, color_blend);
        m.specular_color = mix(m.specular_color, cell_color, color_blend);
    } else {
        // The original code: a constant blend.
        m.albedo = mix(base_color, main_color, color_blend);
    }
    m.specular_power = power_translucency.x;
    m.translucency = power_translucency.y;
    m.edge = edge;

    Light l;
    l.dir = pc_light_dir();
    l.color = unpack_color(pc.light_color);
    l.ambient = unpack_color(pc.ambient_color);

    vec3 rgb = shade_crystal(m, l, N, V);
    float alpha = clamp(1.0 - edge * transparency, 0.0, 1.0);
    out_color = vec4(rgb, alpha);
}
