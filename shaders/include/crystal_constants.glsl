// The values every vertex of a draw shares, in linear light: decoded from the push constants
// once per patch by the tessellation control stage (handed to the evaluation stage as patch
// varyings) and once per vertex on the mesh path. Define CRYSTAL_CONSTANTS_OUT (control stage)
// or CRYSTAL_CONSTANTS_IN (evaluation stage) for the patch varyings.
#ifndef CRYSTAL_CONSTANTS_GLSL
#define CRYSTAL_CONSTANTS_GLSL

#include "push_constants.glsl"
#include "spec_constants.glsl"
#include "color.glsl"

struct CrystalConstants {
    vec3 albedo;         // see v_albedo in crystal_varyings.glsl
    vec3 base_color;
    vec3 specular_color;
    vec3 light_color;
    vec3 ambient_color;
    vec3 light_dir;      // unit vector towards the light
};

CrystalConstants crystal_constants() {
    CrystalConstants c;
    vec3 main_color = unpack_color(pc.main_color);
    c.base_color = unpack_color(pc.base_color);
    if (COLOR_MODE == COLOR_MODE_BLEND) {
        c.albedo = mix(c.base_color, main_color, unpackUnorm2x16(pc.blend_transparency).x);
    } else if (COLOR_MODE == COLOR_MODE_NOISE) {
        c.albedo = main_color;
    } else {
        c.albedo = c.base_color;
    }
    c.specular_color = unpack_color(pc.specular_color);
    c.light_color = unpack_color(pc.light_color);
    c.ambient_color = unpack_color(pc.ambient_color);
    c.light_dir = pc_light_dir();
    return c;
}

#if defined(CRYSTAL_CONSTANTS_OUT)
#define PATCH_VARYING patch out
#elif defined(CRYSTAL_CONSTANTS_IN)
#define PATCH_VARYING patch in
#endif
#ifdef PATCH_VARYING
// Locations 1 to 6 (location 0 is the control points' position).
layout(location = 1) PATCH_VARYING CrystalConstants p_constants;
#endif

#endif
