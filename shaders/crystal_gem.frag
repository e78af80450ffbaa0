#version 450
// `optics = "gem"`: each pixel of the crystal traced once. A full-screen triangle
// (environment.vert) gives every pixel its view ray; see include/gem_pixel.glsl.
#include "gem_pixel.glsl"
