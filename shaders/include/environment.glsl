// The gem's environment: the map's binding, its texels and the bilinear radiance towards a
// direction. Mirrored once on the CPU by `src/core/environment.rs`; `tests/gem.rs` checks the
// GPU against the CPU reference.
#ifndef ENVIRONMENT_GLSL
#define ENVIRONMENT_GLSL

#ifndef ENVIRONMENT_IMAGE
#define ENVIRONMENT_IMAGE 0
#endif

// The environment: an equirectangular map in linear light, +Y up, the map's centre facing -Z
// (environment.rs). vkcrystal's own maps are a storage buffer of half floats (rgb, then 0),
// row major from the top row, after a header of (width, height), filtered here exactly as the
// CPU mirror filters them; a host's own map (ENVIRONMENT_IMAGE, the renderer's
// `use_host_environment`) is an image view sampled through the host's sampler.
#if ENVIRONMENT_IMAGE
layout(set = 0, binding = 1) uniform sampler2D env_image;
#else
layout(std430, set = 0, binding = 0) readonly buffer EnvironmentMap {
    uvec2 texels[];
} env_map;
#endif

#include "gem_push.glsl"

#if !ENVIRONMENT_IMAGE
vec3 env_texel(int x, int y, int width, int height) {
    x = x - width * int(floor(float(x) / float(width)));
    y = clamp(y, 0, height - 1);
    uvec2 t = env_map.texels[1 + y * width + x];
    return vec3(unpackHalf2x16(t.x), unpackHalf2x16(t.y).x);
}
#endif

// The radiance towards unit direction d, bilinear between texel centres (wrapping in
// longitude, clamped at the poles), the map turned about +Y, scaled by the intensity. A host's
// image is filtered as its sampler says (level 0).
vec3 environment_radiance(vec3 d) {
    float rot = -gem_environment_rotation();
    float s = sin(rot), c = cos(rot);
    d = vec3(c * d.x + s * d.z, d.y, -s * d.x + c * d.z);
    float u = 0.5 + atan(d.x, -d.z) * (1.0 / 6.28318530718);
    float v = acos(clamp(d.y, -1.0, 1.0)) * (1.0 / 3.14159265359);
#if ENVIRONMENT_IMAGE
    return textureLod(env_image, vec2(u, v), 0.0).rgb * gem_environment_intensity();
#else
    int width = int(env_map.texels[0].x);
    int height = int(env_map.texels[0].y);
    float fx = u * float(width) - 0.5;
    float fy = v * float(height) - 0.5;
    float x0 = floor(fx), y0 = floor(fy);
    float tx = fx - x0, ty = fy - y0;
    int ix = int(x0), iy = int(y0);
    vec3 top = mix(env_texel(ix, iy, width, height), env_texel(ix + 1, iy, width, height), tx);
    vec3 bottom =
        mix(env_texel(ix, iy + 1, width, height), env_texel(ix + 1, iy + 1, width, height), tx);
    return mix(top, bottom, ty) * gem_environment_intensity();
#endif
}

#endif
