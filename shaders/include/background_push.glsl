// The background pass's push-constant block, mirrored by `BackgroundPush` in `src/core/push.rs`.
#ifndef BACKGROUND_PUSH_GLSL
#define BACKGROUND_PUSH_GLSL
layout(push_constant, std430) uniform BackgroundPush {
    uint top_color;    // sRGB unorm 4x8
    uint bottom_color; // sRGB unorm 4x8
    float rows_start;  // the drawn rows in the whole image, as parts of its height
    float rows_scale;  // (0 and 1 unless a tile of a larger image is drawn)
} bg;
#endif
