#version 450
// `optics = "gem"` under a host's own environment image (see crystal_gem.frag).
#define ENVIRONMENT_IMAGE 1
#include "gem_pixel.glsl"
