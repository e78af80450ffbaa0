#version 450
// `optics = "gem"`: the default fragment stage's facets lit by the gem optics; see
// include/crystal_fragment.glsl and include/gem.glsl. Depth is tested before shading (after
// the renderer's depth pre-pass only each pixel's nearest surface is then shaded).
layout(early_fragment_tests) in;
#define EXACT_NOISE 0
#define GEM 1
#include "crystal_fragment.glsl"
