// The crystal's fragment stage, in two qualities from one source:
// - EXACT_NOISE 0 (crystal.frag, the default): the edge distance is recomputed from the six
//   bisector planes between the vertex's four candidate sites (six dot products, no branch):
//   exact wherever the fragment's nearest site and nearest bisector are among the candidates,
//   which holds across a triangle a few pixels wide except in rare corners where more cells
//   meet.
// - EXACT_NOISE 1 (crystal_reference.frag, `--quality reference`): the original's approach,
//   the full 27 + 27 cell noise in every fragment.
// Both take normals from the derivatives of the exact surface at the fragment.
// What to show and how to colour are specialisation constants (spec_constants.glsl).
#include "push_constants.glsl"
#include "crystal_varyings.glsl"
#include "voronoi.glsl"
#include "color.glsl"
#include "lighting.glsl"
#include "output.glsl"

// The fragment's colour in linear light (premultiplied by nothing; alpha separate).
vec4 crystal_color() {
    vec3 sphere_point = normalize(v_sphere);
    vec3 x = sphere_point * pc.cell_density;

    if (VIEW == VIEW_NOISE) {
        // Figure 2a: grey = F1 (brighter = farther from a site). Written so that the stored
        // sRGB byte is round(255 * F1).
        float f1 = voronoi_nearest(x, pc.seed).f1;
        return vec4(srgb_to_linear(vec3(clamp(f1, 0.0, 1.0))), 1.0);
    }

#if EXACT_NOISE
    Voronoi noise = voronoi(x, pc.seed);
    float edge = noise.edge + read_candidates();
    float cell_value = noise.value;
#else
    // Signed distances to the six bisectors of the four candidate sites. For each candidate,
    // the smallest distance to its three bisectors is >= 0 only for the nearest one, where it
    // is the edge distance: so the edge distance is the largest of the four minima.
    float d01 = v_plane01.w - dot(x, v_plane01.xyz);
    float d02 = v_plane02.w - dot(x, v_plane02.xyz);
    float d03 = v_plane03.w - dot(x, v_plane03.xyz);
    float d12 = v_plane12.w - dot(x, v_plane12.xyz);
    float d13 = v_plane13.w - dot(x, v_plane13.xyz);
    float d23 = v_plane23.w - dot(x, v_plane23.xyz);
    vec4 minima = vec4(min(min(d01, d02), d03), min(min(-d01, d12), d13),
                       min(min(-d02, -d12), d23), min(min(-d03, -d13), -d23));
    float edge = max(max(max(minima.x, minima.y), max(minima.z, minima.w)), 0.0);
    float cell_value = minima.x >= 0.0 ? v_values.x
        : minima.y >= 0.0 ? v_values.y : minima.z >= 0.0 ? v_values.z : v_values.w;
#endif
    vec3 surface = sphere_point * (1.0 + pc.displacement * edge);

    // Facet normal from fine screen-space derivatives. In Vulkan's y-down framebuffer
    // cross(dFdy, dFdx) points towards the viewer; back faces get it flipped so that N always
    // points out of the surface.
    vec3 n = cross(dFdyFine(surface), dFdxFine(surface));
    float len2 = dot(n, n);
    vec3 V = normalize(pc.camera_pos - surface);
    vec3 N = len2 > 1e-30 ? n * inversesqrt(len2) : V;
    if (!gl_FrontFacing) {
        N = -N;
    }

    if (VIEW == VIEW_NORMALS) {
        return vec4(srgb_to_linear(N * 0.5 + 0.5), 1.0);
    }
    if (VIEW == VIEW_WIREFRAME) {
        return vec4(v_albedo, 1.0);
    }

    vec2 blend_transparency = unpackUnorm2x16(pc.blend_transparency);
    vec2 power_translucency = unpackHalf2x16(pc.power_translucency);
    float color_blend = blend_transparency.x;
    float transparency = blend_transparency.y;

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
    m.specular_power = power_translucency.x;
    m.translucency = power_translucency.y;
    m.edge = edge;

    Light l;
    l.dir = v_light_dir;
    l.color = v_light_color;
    l.ambient = v_ambient_color;

    vec3 rgb = shade_crystal(m, l, N, V);
    float alpha = clamp(1.0 - edge * transparency, 0.0, 1.0);
    return vec4(rgb, alpha);
}

void main() {
    write_output(crystal_color());
}
