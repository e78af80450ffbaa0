#version 450
#include "push_constants.glsl"
#include "voronoi.glsl"
#include "color.glsl"
#include "lighting.glsl"
layout(location = 0) in vec3 in_object;
layout(location = 1) in vec3 in_sphere;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 sphere_point = normalize(in_sphere);
    Voronoi noise = voronoi(sphere_point * pc.cell_density, pc.seed);
    uint view = pc_view();

    if (view == VIEW_NOISE) {
        // Figure 2a: grey = F1 (brighter = farther from a site). Written so that the stored
        // sRGB byte is round(255 * F1).
        out_color = vec4(srgb_to_linear(vec3(clamp(noise.f1, 0.0, 1.0))), 1.0);
        return;
    }

    // Facet normal from fine screen-space derivatives of the crystal surface evaluated at this
    // fragment (the per-fragment noise), not of the interpolated triangle: facets and ridges
    // are sharp at pixel resolution whatever the tessellation level, and the shading's ridges
    // are the noise's ridges. In Vulkan's y-down framebuffer cross(dFdy, dFdx) points towards
    // the viewer; back faces get it flipped so that N always points out of the surface.
    vec3 surface = sphere_point * (1.0 + pc.displacement * noise.edge);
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
    uint mode = pc_color_mode();
    if (mode == COLOR_MODE_NOISE) {
        // The report's text: brighter where the noise is larger (edge distance 0.5 = full).
        m.albedo = mix(base_color, main_color, color_blend * clamp(2.0 * noise.edge, 0.0, 1.0));
    } else if (mode == COLOR_MODE_CELLS) {
        // A random colour per Voronoi cell; the highlights take the cell colour too.
        vec3 cell_color = hue_color(noise.value, 0.7, 0.95);
        m.albedo = mix(base_color, cell_color, color_blend);
        m.specular_color = mix(m.specular_color, cell_color, color_blend);
    } else {
        // The original code: a constant blend.
        m.albedo = mix(base_color, main_color, color_blend);
    }
    m.specular_power = power_translucency.x;
    m.translucency = power_translucency.y;
    m.edge = noise.edge;

    Light l;
    l.dir = pc_light_dir();
    l.color = unpack_color(pc.light_color);
    l.ambient = unpack_color(pc.ambient_color);

    vec3 rgb = shade_crystal(m, l, N, V);
    float alpha = clamp(1.0 - noise.edge * transparency, 0.0, 1.0);
    out_color = vec4(rgb, alpha);
}
