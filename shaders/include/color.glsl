// Colour helpers: sRGB bytes from the push constants to linear light, and back.
#ifndef COLOR_GLSL
#define COLOR_GLSL

vec3 srgb_to_linear(vec3 c) {
    vec3 lo = c / 12.92;
    vec3 hi = pow((c + 0.055) / 1.055, vec3(2.4));
    return mix(hi, lo, lessThanEqual(c, vec3(0.04045)));
}

// The inverse of srgb_to_linear (the encoding of an _SRGB attachment); negative values
// become 0, values above 1 stay above 1 (the attachment clamps).
vec3 linear_to_srgb(vec3 c) {
    c = max(c, vec3(0.0));
    vec3 lo = c * 12.92;
    vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(hi, lo, lessThanEqual(c, vec3(0.0031308)));
}

vec3 unpack_color(uint packed_srgb) {
    return srgb_to_linear(unpackUnorm4x8(packed_srgb).rgb);
}

// A saturated colour from a hue in [0, 1), in linear light.
vec3 hue_color(float hue, float saturation, float value) {
    vec3 k = clamp(abs(fract(hue + vec3(0.0, 2.0 / 3.0, 1.0 / 3.0)) * 6.0 - 3.0) - 1.0, 0.0, 1.0);
    return srgb_to_linear(value * mix(vec3(1.0), k, saturation));
}

#endif
