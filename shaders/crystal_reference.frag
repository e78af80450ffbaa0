#version 450
// `--quality reference`: the exact noise per fragment; see include/crystal_fragment.glsl.
#define EXACT_NOISE 1
#include "crystal_fragment.glsl"
