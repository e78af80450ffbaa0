// The gem's values in the push block: they travel in the words that only the report's model
// reads (push_constants.glsl says which, `src/core/push.rs` packs them; `tests/push_layout.rs`
// checks the block's offsets), and the one specialisation constant of the gem's stages.
#ifndef GEM_PUSH_GLSL
#define GEM_PUSH_GLSL

#include "push_constants.glsl"
#include "color.glsl"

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

#endif
