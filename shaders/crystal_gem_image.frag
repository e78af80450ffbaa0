#version 450
// `optics = "gem"` under a host's own environment image (see crystal_gem.frag and
// include/gem.glsl).
layout(early_fragment_tests) in;
#define EXACT_NOISE 0
#define GEM 1
#define ENVIRONMENT_IMAGE 1
#include "crystal_fragment.glsl"
