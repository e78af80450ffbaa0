// The gem optics (`optics = "gem"`): a view ray's reflection, the light's highlight and what
// refracts through the crystal, segment by segment, in one channel or three (dispersion).
// Built from environment.glsl (the map), dielectric.glsl (the formulas) and gem_surface.glsl
// (the inner ray meeting the exact surface). Mirrored once on the CPU by the test suite's
// reference renderer (`tests/common/gem_reference.rs`, `Scene::trace_channel`), which
// `tests/gem.rs` checks the GPU against.
#ifndef GEM_GLSL
#define GEM_GLSL

#extension GL_EXT_control_flow_attributes : require

#ifndef ENVIRONMENT_IMAGE
#define ENVIRONMENT_IMAGE 0
#endif

#include "push_constants.glsl"
#include "hash.glsl"
#include "color.glsl"
#include "environment.glsl"
#include "dielectric.glsl"
#include "gem_surface.glsl"

// The radiance carried back, in the channels of `mask`, along a view ray that meets the surface
// at p with outward normal n, for the index ior: the reflection, the light's highlight and
// what refracts through the crystal (up to gem_bounces() inner segments; what is left after
// the last leaves along its direction, so no energy is lost).
vec3 gem_trace(float ior, vec3 p, vec3 dir, vec3 n, vec3 light_dir, vec3 light, vec3 mask) {
    // A normal from the pixel's footprint may face a little away from the ray at a contour (a
    // facet beyond the nearer crease): turn it to graze instead, as the exact surface's
    // first hit always faces the ray.
    float facing = -dot(dir, n);
    if (facing < 1e-3) {
        n = normalize(n + (facing - 1e-3) * dir);
    }
    float cos_i = -dot(dir, n);
    float r = fresnel_dielectric(cos_i, 1.0 / ior);
    vec3 mirror = reflect(dir, n);
    vec3 radiance = r * environment_radiance(mirror);
    radiance += r * light * pow(max(dot(mirror, light_dir), 0.0), gem_highlight_power());
    vec3 d;
    if (!refract_ray(dir, n, 1.0 / ior, d)) {
        return radiance * mask;
    }
    vec3 at = p;
    vec3 throughput = vec3(1.0 - r);
    uint bounces = gem_bounces();
    for (uint i = 0u; i < bounces; ++i) {
        float t;
        vec3 m;
        if (!gem_leave(at, d, t, m)) {
            break;
        }
        throughput *= transmittance(t);
        at += t * d;
        float ri = fresnel_dielectric(dot(d, m), ior);
        vec3 out_dir;
        if (refract_ray(d, -m, ior, out_dir)) {
            radiance += throughput * (1.0 - ri) * environment_radiance(out_dir);
        }
        throughput *= ri;
        d = reflect(d, -m);
    }
    return (radiance + throughput * environment_radiance(d)) * mask;
}

// The gem's colour at surface point p (outward normal n) seen along unit dir: without
// dispersion one path carries all three channels; with it each channel follows its own index.
vec3 gem_color(vec3 p, vec3 dir, vec3 n, vec3 light_dir, vec3 light) {
    float ior = gem_ior();
    if (!GEM_DISPERSION) {
        return gem_trace(ior, p, dir, n, light_dir, light, vec3(1.0));
    }
    // One call site for the three channels (each added to zeros in the other two, so the sum
    // is the three paths' colours exactly): written out three times, the trace tripled the
    // code lavapipe's LLVM compiles.
    vec3 iors = channel_iors(ior, gem_abbe());
    vec3 color = vec3(0.0);
    [[dont_unroll]] for (int c = 0; c < 3; ++c) {
        float channel_ior = c == 0 ? iors.x : (c == 1 ? iors.y : iors.z);
        vec3 mask = vec3(c == 0 ? 1.0 : 0.0, c == 1 ? 1.0 : 0.0, c == 2 ? 1.0 : 0.0);
        color += gem_trace(channel_ior, p, dir, n, light_dir, light, mask);
    }
    return color;
}

#endif
