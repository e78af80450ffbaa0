// The crystal's push-constant block: every property and the camera, 128 bytes.
// Mirrored once in Rust by `src/core/push.rs` (`PushConstants`); a test compares the member offsets
// of the compiled SPIR-V with the Rust struct. Colours are sRGB bytes as the user gave them
// (unorm 4x8; the alpha byte is unused, except specular_color's, which holds the specular
// strength) and are decoded to linear light in `color.glsl`.
// The gem optics (`optics = "gem"`, gem.glsl) has no use for the report model's colours and
// factors; its values take their words (marked "gem:"), so the block stays 128 bytes.
#ifndef PUSH_CONSTANTS_GLSL
#define PUSH_CONSTANTS_GLSL

layout(push_constant, std430) uniform CrystalPush {
    mat4 view_proj;          // object space (the unit sphere at the origin) to clip space
    vec3 camera_pos;         // object space
    float cell_density;      // Voronoi cells per unit of sphere radius
    float displacement;      // radii per cell unit of edge distance
    uint light_dir_oct;      // unit vector towards the light, octahedral snorm 2x16
    uint seed;               // moves the noise lattice
    uint tess_level;         // low 16 bits: the highest tessellation level;
                             // gem: high 16 bits, environment rotation (turns, unorm16)
    uint main_color;         // sRGB unorm 4x8; gem: absorption colour, bounces in the alpha byte
    uint base_color;         // gem: ior (float bits)
    uint specular_color;     // alpha: specular strength (unorm)
    uint light_color;
    uint ambient_color;      // gem: Abbe number (float bits; 0: no dispersion)
    uint blend_transparency; // unorm 2x16: colour blend, transparency;
                             // gem: absorption distance (float bits)
    uint power_translucency; // half 2x16: specular power, translucency g;
                             // gem: specular power, environment intensity
    uint viewport;           // render area in pixels: width | height << 16
} pc;

uint pc_tess_level() { return pc.tess_level & 0xffffu; }
vec2 pc_viewport() { return vec2(float(pc.viewport & 0xffffu), float(pc.viewport >> 16)); }

vec3 oct_decode(vec2 e) {
    vec3 v = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (v.z < 0.0) {
        v.xy = (1.0 - abs(v.yx)) * vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0);
    }
    return normalize(v);
}

vec3 pc_light_dir() { return oct_decode(unpackSnorm2x16(pc.light_dir_oct)); }

#endif
