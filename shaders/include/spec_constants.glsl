// The fragment stages' specialisation constants: a pipeline is made per (view, colour mode) in
// use, and the driver drops the code of the others. On lavapipe that matters: its SIMD
// fragment code runs both sides of every branch, uniform or not. Mirrored by
// `core::renderer::spec_id` in Rust; a test checks the IDs in the SPIR-V and these values.
#ifndef SPEC_CONSTANTS_GLSL
#define SPEC_CONSTANTS_GLSL

#define VIEW_SHADED 0u
#define VIEW_NOISE 1u
#define VIEW_NORMALS 2u
#define VIEW_WIREFRAME 3u
layout(constant_id = 0) const uint VIEW = VIEW_SHADED;

#define COLOR_MODE_BLEND 0u
#define COLOR_MODE_NOISE 1u
#define COLOR_MODE_CELLS 2u
layout(constant_id = 1) const uint COLOR_MODE = COLOR_MODE_BLEND;

// How the colour attachment stores what a fragment stage computes in linear light:
// LINEAR for _SRGB formats (the hardware encodes) and float formats (HDR, unclamped),
// SRGB for UNORM formats (the stage encodes, see output.glsl).
#define OUTPUT_LINEAR 0u
#define OUTPUT_SRGB 1u
layout(constant_id = 3) const uint OUTPUT_ENCODING = OUTPUT_LINEAR;

// The colour attachment's samples per pixel, where the device puts them at Vulkan's standard
// locations (else 1): with 4, the default stage draws an occluding ridge through the sample
// mask (crystal_fragment.glsl).
layout(constant_id = 5) const uint SAMPLES = 1u;

#endif
