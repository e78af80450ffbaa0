#version 450
// The default fragment stage: see include/crystal_fragment.glsl.
#define EXACT_NOISE 0
#include "crystal_fragment.glsl"
