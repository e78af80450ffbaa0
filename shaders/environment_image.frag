#version 450
// The environment along each pixel's view ray, from a host's own environment image (see
// environment.frag and include/gem.glsl).
#define ENVIRONMENT_IMAGE 1
#include "gem.glsl"
#include "output.glsl"
layout(location = 0) noperspective in vec4 v_ray_point;
void main() {
    vec3 dir = normalize(v_ray_point.xyz / v_ray_point.w - pc.camera_pos);
    write_output(vec4(environment_radiance(dir), 1.0));
}
