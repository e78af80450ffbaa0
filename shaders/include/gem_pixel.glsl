// A gem's pixel, traced once: the fragment stage of a full-screen triangle (environment.vert,
// whose homogeneous ray points interpolate exactly). The view ray meets the crystal's mesh
// through its ray tree (bvh.glsl), is refined onto the exact surface of the facet it meets
// (gem_surface.glsl), and gem.glsl follows the tree of paths from there. With MSAA the view
// rays through the pixel's samples (2, 4 or 8 at the standard locations; 16 covers whole
// pixels) set its coverage (the sample mask), so silhouettes are antialiased as the
// rasterizer would; the depth is the hit's, tested against the host's
// depth attachment as a triangle's would be.
#ifndef GEM_PIXEL_GLSL
#define GEM_PIXEL_GLSL

#extension GL_EXT_control_flow_attributes : require

#include "gem.glsl"
#include "output.glsl"
#include "spec_constants.glsl"

layout(location = 0) noperspective in vec4 v_ray_point;

// Where the view ray through the homogeneous point `ray_point` first meets the crystal (the
// mesh, from outside): its distance along the unit direction and the triangle; with `any`,
// only whether it does (t and the triangle those of some hit).
bool gem_view_hit(vec4 ray_point, bool any, out vec3 dir, out float t, out uint triangle) {
    dir = normalize(ray_point.xyz / ray_point.w - pc.camera_pos);
    return bvh_walk(pc.camera_pos, dir, 0.0, 1e30, BVH_ENTERING, any, t, triangle);
}

// Sample s's offset from the pixel's centre in Vulkan's standard locations for SAMPLES (2, 4
// or 8; the renderer sets SAMPLES to 1 where the device does not use the standard locations).
vec2 sample_offset(int s) {
    const vec2 two[2] = vec2[2](vec2(0.25, 0.25), vec2(-0.25, -0.25));
    const vec2 four[4] = vec2[4](vec2(-0.125, -0.375), vec2(0.375, -0.125), vec2(-0.375, 0.125),
                                 vec2(0.125, 0.375));
    const vec2 eight[8] = vec2[8](vec2(0.0625, -0.1875), vec2(-0.0625, 0.1875),
                                  vec2(0.3125, 0.0625), vec2(-0.1875, -0.3125),
                                  vec2(-0.3125, 0.3125), vec2(-0.4375, -0.0625),
                                  vec2(0.1875, 0.4375), vec2(0.4375, -0.4375));
    return SAMPLES == 2u ? two[s] : (SAMPLES == 4u ? four[s] : eight[s]);
}

void main() {
    // The ray point moves linearly across the screen: its derivatives place the samples' rays.
    vec4 ray_dx = dFdx(v_ray_point);
    vec4 ray_dy = dFdy(v_ray_point);
    vec3 dir;
    float t;
    uint triangle;
    bool centre = gem_view_hit(v_ray_point, false, dir, t, triangle);
    int mask = centre ? 1 : 0;
    if (SAMPLES > 1u && SAMPLES <= 8u) {
        // Coverage from the samples' own rays; shading at the centre's hit, or where the
        // centre misses, at the first covered sample's (the nearest hit); the others only
        // need to know whether they hit.
        mask = 0;
        [[dont_unroll]] for (int s = 0; s < int(SAMPLES); ++s) {
            vec3 sample_dir;
            float sample_t;
            uint sample_triangle;
            vec2 o = sample_offset(s);
            if (gem_view_hit(v_ray_point + o.x * ray_dx + o.y * ray_dy, centre, sample_dir,
                             sample_t, sample_triangle)) {
                mask |= 1 << s;
                if (!centre) {
                    centre = true;
                    dir = sample_dir;
                    t = sample_t;
                    triangle = sample_triangle;
                }
            }
        }
    }
    if (mask == 0) {
        discard;
    }
    gl_SampleMask[0] = SAMPLES > 1u && SAMPLES <= 8u ? mask : -1;
    // Onto the exact surface of the triangle's facet (gem_surface.glsl).
    vec3 n = bvh_payload(triangle);
    vec3 p = gem_refine(pc.camera_pos, dir, t, triangle, n);
    vec4 clip = pc.view_proj * vec4(p, 1.0);
    gl_FragDepth = clip.z / clip.w;
    vec3 light = unpack_color(pc.light_color) * unpackUnorm4x8(pc.specular_color).w;
    write_output(vec4(gem_color(p, dir, gem_normal(p, n), pc_light_dir(), light), 1.0));
}

#endif
