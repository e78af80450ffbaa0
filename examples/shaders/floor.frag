#version 450
// A checkerboard in linear light, fading out towards the floor's edge; ENCODE_SRGB for
// UNORM targets (the host encodes its own colours, as vkcrystal does).
layout(constant_id = 0) const uint ENCODE_SRGB = 0u;
layout(location = 0) in vec2 in_xz;
layout(location = 0) out vec4 out_color;
void main() {
    vec2 cell = floor(in_xz * 2.0);
    float checker = mod(cell.x + cell.y, 2.0);
    vec3 color = mix(vec3(0.03, 0.035, 0.045), vec3(0.25, 0.26, 0.29), checker);
    color *= 1.0 - smoothstep(2.0, 4.0, length(in_xz));
    if (ENCODE_SRGB == 1u) {
        color = mix(1.055 * pow(color, vec3(1.0 / 2.4)) - 0.055, color * 12.92,
                    lessThanEqual(color, vec3(0.0031308)));
    }
    out_color = vec4(color, 1.0);
}
