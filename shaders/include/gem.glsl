// The gem optics (`optics = "gem"`): exact dielectric Fresnel, refraction and total internal
// reflection, dispersion from an Abbe number, Beer-Lambert absorption, the ray inside meeting
// the crystal's exact surface, and the environment it all reflects and refracts. Mirrored once
// on the CPU by `src/core/optics.rs` (the formulas) and `src/core/environment.rs` (the map and
// its bilinear lookup); `tests/gem.rs` checks the GPU against the CPU reference.
//
// The gem's values travel in the words of the push block that only the report's model reads
// (push_constants.glsl says which), read here by gem_*() accessors; the environment is the
// renderer's descriptor set 0.
#ifndef GEM_GLSL
#define GEM_GLSL

#extension GL_EXT_control_flow_attributes : require

#ifndef ENVIRONMENT_IMAGE
#define ENVIRONMENT_IMAGE 0
#endif

#include "push_constants.glsl"
#include "hash.glsl"
#include "color.glsl"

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

uint gem_bounces() { return pc.main_color >> 24; }
vec3 gem_absorption_color() { return unpack_color(pc.main_color); }
float gem_ior() { return uintBitsToFloat(pc.base_color); }
float gem_abbe() { return uintBitsToFloat(pc.ambient_color); }
float gem_absorption_distance() { return uintBitsToFloat(pc.blend_transparency); }
float gem_highlight_power() { return unpackHalf2x16(pc.power_translucency).x; }
float gem_environment_intensity() { return unpackHalf2x16(pc.power_translucency).y; }
// Whether the channels part (dispersion on): a specialisation constant, so that the pipeline
// without dispersion carries one path per pixel, not four (lavapipe runs both sides of a
// branch).
layout(constant_id = 4) const bool GEM_DISPERSION = false;

// Radians about +Y.
float gem_environment_rotation() { return float(pc.tess_level >> 16) * (6.28318530718 / 65536.0); }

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

// The exact unpolarised Fresnel reflectance for cos_i (> 0) on the ray's side and
// eta = n_incident / n_transmitted; 1 past the critical angle.
float fresnel_dielectric(float cos_i, float eta) {
    if (eta == 1.0) {
        return 0.0;  // no interface
    }
    cos_i = clamp(cos_i, 0.0, 1.0);
    float sin_t2 = eta * eta * (1.0 - cos_i * cos_i);
    if (sin_t2 >= 1.0) {
        return 1.0;
    }
    float cos_t = sqrt(1.0 - sin_t2);
    float rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    float rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (rs * rs + rp * rp);
}

// The refracted direction of unit d through unit normal n facing the ray; false past the
// critical angle.
bool refract_ray(vec3 d, vec3 n, float eta, out vec3 t) {
    float cos_i = -dot(d, n);
    float sin_t2 = eta * eta * (1.0 - cos_i * cos_i);
    if (sin_t2 >= 1.0) {
        t = d;
        return false;
    }
    t = normalize(eta * d + (eta * cos_i - sqrt(1.0 - sin_t2)) * n);
    return true;
}

// Each channel's index at the C, d and F lines (656.3, 587.6, 486.1 nm) from ior at d and the
// Abbe number (Cauchy through n_d); ior for all three when abbe is 0.
vec3 channel_iors(float ior, float abbe) {
    if (abbe <= 0.0) {
        return vec3(ior);
    }
    vec3 inv2 = 1.0 / (vec3(656.3, 587.6, 486.1) * vec3(656.3, 587.6, 486.1));
    float b = (ior - 1.0) / abbe / (inv2.z - inv2.x);
    float a = ior - b * inv2.y;
    return a + b * inv2;
}

// Beer-Lambert: white becomes the absorption colour over the absorption distance.
vec3 transmittance(float distance) {
    return pow(max(gem_absorption_color(), vec3(0.0)),
               vec3(distance / max(gem_absorption_distance(), 1e-9)));
}

// The outward unit normal of the facet `facet` at surface point q: the field's gradient.
vec3 gem_normal(vec3 q, vec4 facet) {
    float rho = length(q);
    vec3 u = q / rho;
    vec3 n = facet.xyz;
    return normalize(u + (pc.displacement * pc.cell_density / rho) * (n - dot(n, u) * u));
}

// A facet's surface along the ray: g(s) = |q| - 1 - D (w - k q.n / |q|), q = o + s d, and
// its slope dg/ds.
vec2 facet_g(vec4 plane, vec3 o, vec3 d, float s) {
    float D = pc.displacement;
    float k = pc.cell_density;
    vec3 q = o + s * d;
    float rho = length(q);
    float qn = dot(q, plane.xyz);
    float qd = dot(q, d);
    return vec2(rho - 1.0 - D * (plane.w - k * qn / rho),
                qd / rho + D * k * (dot(d, plane.xyz) / rho - qn * qd / (rho * rho * rho)));
}

// Where a facet's surface is crossed from inside to outside after t, by t_max: Newton's
// method from t where the ray heads out of the facet, else from t_max (a facet's solid is
// bounded and star-shaped, so a ray from inside always leaves it, on the far side if not
// ahead). The first step's estimate is refined only where it could beat `best` (the facets
// are nearly flat, so one step lands close). t_max + 1 where no such crossing is found.
float facet_exit(vec4 plane, vec3 o, vec3 d, float t, float t_max, float best) {
    vec2 g = facet_g(plane, o, d, t);
    float s = g.y > 0.0 ? t : t_max;
    if (g.y <= 0.0) {
        g = facet_g(plane, o, d, s);
    }
    s = abs(g.y) > 1e-6 ? clamp(s - g.x / g.y, t, t_max) : s;
    if (s > best + 0.05) {
        return t_max + 1.0;
    }
    for (int i = 0; i < 3; ++i) {
        g = facet_g(plane, o, d, s);
        s = abs(g.y) > 1e-6 ? clamp(s - g.x / g.y, t, t_max) : s;
    }
    g = facet_g(plane, o, d, s);
    return abs(g.x) < 1e-4 && g.y > 0.0 && s > t + 1e-5 ? s : t_max + 1.0;
}

// Where x = k q / |q| (q = o + s d, s > t) first leaves the lattice cube [base, base + 1]^3:
// x_i = c where k q_i = c |q|, a quadratic in s once squared (keeping the roots of the right
// sign). Within the cube the 27 cells around it, and so the nearest site's bisectors, are the
// same as the noise finds at any of its points.
float cube_exit(vec3 o, vec3 d, float t, vec3 base, float t_max) {
    float k = pc.cell_density;
    float limit = t_max;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 2; ++j) {
            float c = base[i] + float(j);
            float a = k * k * d[i] * d[i] - c * c;
            float b = 2.0 * (k * k * o[i] * d[i] - c * c * dot(o, d));
            float cc = k * k * o[i] * o[i] - c * c * dot(o, o);
            float disc = b * b - 4.0 * a * cc;
            if (disc < 0.0 || abs(a) < 1e-12) {
                continue;
            }
            float root = sqrt(disc);
            for (int r = 0; r < 2; ++r) {
                float s = (-b + (r == 0 ? -root : root)) / (2.0 * a);
                if (s > t + 1e-6 && s < limit && k * (o[i] + s * d[i]) * c >= 0.0) {
                    limit = s;
                }
            }
        }
    }
    return limit;
}

// The most lattice cubes or spikes one inner segment may pass (a segment that has not met the
// surface by then ends where it is, as one that leaves the bounding sphere does).
const int GEM_SEGMENT_STEPS = 16;

// The index of the site of `sites` nearest to x.
int nearest_of(vec3 sites[27], vec3 x) {
    int best = 0;
    float d2 = 1e30;
    for (int c = 0; c < 27; ++c) {
        vec3 v = sites[c] - x;
        float e = dot(v, v);
        if (e < d2) {
            d2 = e;
            best = c;
        }
    }
    return best;
}

// The bisector plane between sites a (the nearest) and b, in noise space: xyz the unit normal
// pointing away from a, w such that w - dot(x, xyz) is the signed distance from x.
vec4 bisector(vec3 a, vec3 b) {
    vec3 n = normalize(b - a);
    return vec4(n, dot(0.5 * (a + b), n));
}

// The exact field |q| - 1 - D e at q (noise position x = k q / |q|) from the 27 sites of x's
// lattice cube, nearest site index m: the edge distance is the smallest of m's bisectors'
// distances, and `facet` that bisector.
float sites_field(vec3 sites[27], int m, vec3 q, vec3 x, out vec4 facet) {
    float e = 1e30;
    facet = vec4(0.0, 0.0, 1.0, 0.0);
    for (int c = 0; c < 27; ++c) {
        if (c != m) {
            vec4 plane = bisector(sites[m], sites[c]);
            float dist = plane.w - dot(x, plane.xyz);
            if (dist < e) {
                e = dist;
                facet = plane;
            }
        }
    }
    return length(q) - 1.0 - pc.displacement * max(e, 0.0);
}

// Where the ray from inside point o along unit d first meets the exact surface: (t, normal).
// Inside the unit sphere everything is inside: the ray skips across it. Within a lattice cube
// of the noise the 27 sites around it are the ones the noise reads at any of its points, and
// the crystal around the nearest site is the intersection of that site's facet solids (the
// radius is 1 + D min_j d_j): the ray leaves it at the nearest of its facets' exits
// (facet_exit, for the site's 26 bisectors). That exit is taken if it comes before the cube's
// edge with the same site still the nearest; else the search goes on from there (the ray passed
// into another spike's domain, or into the next cube), or, where the field there is outside
// (the ray left through a domain the cube's planes did not cover), the crossing is taken on
// the secant of the field between the step's two ends.
bool gem_leave(vec3 o, vec3 d, out float t_hit, out vec3 normal) {
    float k = pc.cell_density;
    float bound = (1.0 + pc.displacement) * 1.001 + 1e-3;
    float b = dot(o, d);
    float t_max = -b + sqrt(max(b * b - (dot(o, o) - bound * bound), 0.0));
    float t = 1e-4;
    float f = -1.0;  // the field at t (negative: inside)
    t_hit = t_max;
    normal = d;
    // lavapipe runs both sides of every branch and every loop at least once: the loop below
    // does the same work whatever happens, and the rare cases take no extra noise.
    vec3 sites[27];
    for (int step = 0; step < GEM_SEGMENT_STEPS; ++step) {
        vec3 q = o + t * d;
        float rho = length(q);
        if (rho < 1.0 - 1e-4) {
            // Within the unit sphere all is inside (the radius is 1 + D e, e >= 0): on to where
            // the ray leaves it.
            float bq = dot(q, d);
            t += -bq + sqrt(max(bq * bq - (rho * rho - 1.0), 0.0));
            continue;
        }
        vec3 x = q * (k / rho);
        vec3 base = floor(x);
        ivec3 cell = ivec3(base);
        for (int c = 0; c < 27; ++c) {
            ivec3 offset = ivec3(c % 3, (c / 3) % 3, c / 9) - 1;
            sites[c] = base + vec3(offset) + hash_to_unit(cell_hash(cell + offset, pc.seed));
        }
        int m = nearest_of(sites, x);
        // The field where the step starts, from the sites.
        vec4 facet_t;
        f = sites_field(sites, m, q, x, facet_t);
        if (f >= 0.0) {
            if (step == 0) {
                // A contour pixel's point may lie off the exact surface, outside: nothing to
                // meet from there.
                return false;
            }
            // On the surface already (after crossing the unit sphere into a valley, or a
            // crystal without displacement): the exit is here.
            t_hit = t;
            normal = gem_normal(q, facet_t);
            return true;
        }
        float limit = cube_exit(o, d, t, base, t_max);
        float best = limit;
        vec4 best_plane = vec4(0.0, 0.0, 1.0, 0.0);
        for (int c = 0; c < 27; ++c) {
            if (c == m) {
                continue;
            }
            vec4 plane = bisector(sites[m], sites[c]);
            float s = facet_exit(plane, o, d, t, t_max, best);
            if (s < best) {
                best = s;
                best_plane = plane;
            }
        }
        vec3 qb = o + best * d;
        vec3 xb = qb * (k / length(qb));
        int mb = nearest_of(sites, xb);
        if (best < limit && mb == m) {
            // On a facet of the nearest site, inside the cube: the exit.
            t_hit = best;
            normal = gem_normal(qb, best_plane);
            return true;
        }
        // The field there, from the same sites (the cube's, up to its boundary).
        vec4 facet_b;
        float fb = sites_field(sites, mb, qb, xb, facet_b);
        if (fb < 0.0) {
            t = best + 1e-5;
            f = fb;
            continue;
        }
        // Outside there: the ray left through a domain the planes above did not cover, within
        // (t, best]: the secant of the field between the two ends, on the facet found at best.
        t_hit = t + (best - t) * (-f / max(fb - f, 1e-9));
        normal = gem_normal(o + t_hit * d, facet_b);
        return true;
    }
    return false;
}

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
