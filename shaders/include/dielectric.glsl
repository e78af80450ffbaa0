// A dielectric's optics: exact unpolarised Fresnel reflectance, refraction and total internal
// reflection, dispersion from an Abbe number, Beer-Lambert absorption. Mirrored once on the
// CPU by `src/core/optics.rs` (its formulas, unit-tested there); `tests/gem.rs` checks the GPU
// against the CPU reference.
#ifndef DIELECTRIC_GLSL
#define DIELECTRIC_GLSL

#include "gem_push.glsl"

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

#endif
