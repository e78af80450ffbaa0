// The gem optics (`optics = "gem"`): a view ray's reflection, the light's highlight and the
// tree of paths through and around the crystal, in one channel or three (dispersion). After
// the first hit (the exact surface, from the raster pass) rays meet the crystal's crease-cut
// mesh through its ray tree (bvh.glsl), with the exact surface's normal at each hit
// (gem_surface.glsl). Built from environment.glsl (the map) and dielectric.glsl (the
// formulas). The GPU mirror of `trace_gem` and `gem_color` in `src/core/optics.rs`, which
// `tests/gem.rs` checks it against image by image; the module's documentation there says
// what is followed and what is dropped.
#ifndef GEM_GLSL
#define GEM_GLSL

#extension GL_EXT_control_flow_attributes : require

#ifndef ENVIRONMENT_IMAGE
#define ENVIRONMENT_IMAGE 0
#endif

#include "push_constants.glsl"
#include "color.glsl"
#include "environment.glsl"
#include "dielectric.glsl"
#include "gem_surface.glsl"
#include "bvh.glsl"

// optics::GEM_STACK, GEM_CUT, GEM_RAY_OFFSET.
const int GEM_STACK = 8;
const float GEM_CUT = 1.0 / 256.0;
const float GEM_RAY_OFFSET = 1e-4;

// optics::gem_segment_budget.
uint gem_segment_budget(uint bounces) { return 4u * bounces + 2u; }

// One branch of the tree of paths (optics::Branch).
struct GemBranch {
    vec3 origin;
    vec3 dir;
    float weight;
    vec3 throughput;
    bool inside;
    uint depth;
};

// The normal turned, where it faces away from the ray, until the ray grazes it (optics::facing).
vec3 gem_facing(vec3 n, vec3 dir) {
    float f = -dot(dir, n);
    return f < 1e-3 ? normalize(n + (f - 1e-3) * dir) : n;
}

// Where the ray next meets the surface, leaving it (from inside) or entering it: its distance
// and the outward normal there (GemGeometry::next_hit).
bool gem_next_hit(vec3 o, vec3 d, bool inside, out float t, out vec3 m) {
    uint triangle;
    m = d;
    if (!bvh_closest(o, d, GEM_RAY_OFFSET, 1e30, inside ? BVH_LEAVING : BVH_ENTERING, t,
                     triangle)) {
        return false;
    }
    m = gem_normal(o + t * d, bvh_payload(triangle));
    return true;
}

// The branches that wait while one is followed: per invocation, so no function takes the
// array as an argument.
GemBranch gem_stack[GEM_STACK];
int gem_top;

// Of two branches, the one followed (the larger share; the transmitted `b` on a tie); the
// other waits on the stack, or where it is below the cut or the stack is full, leaves along
// its direction now (its radiance added to `radiance`).
GemBranch gem_split(GemBranch a, bool has_b, GemBranch b, inout vec3 radiance) {
    if (!has_b) {
        return a;
    }
    bool b_goes = b.weight >= a.weight;
    GemBranch go = a;
    GemBranch wait = b;
    if (b_goes) {
        go = b;
        wait = a;
    }
    if (wait.weight >= GEM_CUT && gem_top < GEM_STACK) {
        gem_stack[gem_top] = wait;
        gem_top += 1;
    } else if (wait.weight > 0.0) {
        radiance += wait.throughput * environment_radiance(wait.dir);
    }
    return go;
}

// The radiance carried back, in the channels of `mask`, along a view ray that meets the surface
// at p with outward normal n, for the index ior: the reflection, the light's highlight and the
// tree of paths (optics::trace_gem).
vec3 gem_trace(float ior, vec3 p, vec3 dir, vec3 n, vec3 light_dir, vec3 light, vec3 mask) {
    n = gem_facing(n, dir);
    float r = fresnel_dielectric(-dot(dir, n), 1.0 / ior);
    vec3 mirror = reflect(dir, n);
    vec3 radiance = r * light * pow(max(dot(mirror, light_dir), 0.0), gem_highlight_power());
    GemBranch reflected = GemBranch(p, mirror, r, vec3(r), false, 0u);
    vec3 refracted;
    bool refracts = refract_ray(dir, n, 1.0 / ior, refracted);
    GemBranch transmitted = GemBranch(p, refracted, 1.0 - r, vec3(1.0 - r), true, 0u);
    gem_top = 0;
    GemBranch current = gem_split(reflected, refracts, transmitted, radiance);
    uint bounces = gem_bounces();
    uint budget = gem_segment_budget(bounces);
    uint segments = 0u;
    // Each pass of the loop ends a branch or traces a segment: at most the budget's segments
    // and, for each, the two branches it may end.
    for (uint pass = 0u; pass < 3u * budget + 2u; ++pass) {
        float t = 0.0;
        vec3 m = current.dir;
        bool hit = false;
        if (current.depth < bounces && segments < budget) {
            segments += 1u;
            hit = gem_next_hit(current.origin, current.dir, current.inside, t, m);
        }
        if (!hit) {
            radiance += current.throughput * environment_radiance(current.dir);
            if (gem_top == 0) {
                break;
            }
            gem_top -= 1;
            current = gem_stack[gem_top];
        } else {
            vec3 throughput = current.throughput;
            if (current.inside) {
                throughput *= transmittance(t);
            }
            vec3 at = current.origin + t * current.dir;
            vec3 normal = gem_facing(current.inside ? -m : m, current.dir);
            float eta = current.inside ? ior : 1.0 / ior;
            float ri = fresnel_dielectric(-dot(current.dir, normal), eta);
            GemBranch mirrored = GemBranch(at, reflect(current.dir, normal), current.weight * ri,
                                           throughput * ri, current.inside, current.depth + 1u);
            vec3 out_dir;
            bool passes = refract_ray(current.dir, normal, eta, out_dir) && ri < 1.0;
            GemBranch passed = GemBranch(at, out_dir, current.weight * (1.0 - ri),
                                         throughput * (1.0 - ri), !current.inside,
                                         current.depth + 1u);
            current = gem_split(mirrored, passes, passed, radiance);
        }
    }
    return radiance * mask;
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
