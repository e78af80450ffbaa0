// The background pass's push-constant block, mirrored by `BackgroundPush` in `src/core/push.rs`.
#ifndef BACKGROUND_PUSH_GLSL
#define BACKGROUND_PUSH_GLSL
layout(push_constant, std430) uniform BackgroundPush {
    uint top_color;    // sRGB unorm 4x8
    uint bottom_color; // sRGB unorm 4x8
} bg;
#endif
