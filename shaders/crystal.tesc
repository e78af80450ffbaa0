#version 450
// Screen-space adaptive tessellation: each edge's level comes from its projected length (and
// the cells it crosses) and depends only on its two endpoints, so patches sharing an edge
// agree (no cracks). The `tessellation` property is the highest level. Patches wholly outside
// the view are culled. Also decodes the draw's colours once per patch (crystal_constants.glsl).
#include "push_constants.glsl"
#define CRYSTAL_CONSTANTS_OUT
#include "crystal_constants.glsl"
layout(vertices = 3) out;
layout(location = 0) in vec3 in_position[];
layout(location = 0) out vec3 out_position[];

// 1: adaptive levels and culling (the default); 0: every patch uniformly at the highest level,
// as the original's fixed mesh (the reference). Mirrored by `core::renderer::spec_id::ADAPTIVE`.
layout(constant_id = 2) const bool ADAPTIVE = true;

// Target length of a generated edge on screen, in pixels. The vertices snap onto the ridges
// and valleys (crystal_varyings.glsl) and the fragments find their facet on the exact surface,
// so the chords no longer have to be short to follow the creases: only the facets' own
// curvature and the smallest facets need vertices.
const float TARGET_EDGE_PIXELS = 12.0;
// At least this many generated edges per cell unit along a patch edge, so that facets narrower
// than a cell keep vertices of their own however small the crystal is on screen (measured
// against the exact surface at 512x512, seed: 6 per cell put 1.8 % of the fully covered pixels
// on the wrong facet, 8 per cell 1.4 %, 9 per cell 1.0 % with 80k primitives at 1280x720,
// 10 per cell 0.96 % with 93k)...
const float SEGMENTS_PER_CELL = 9.0;
// ...but never generated edges shorter than this on screen.
const float MIN_EDGE_PIXELS = 2.0;

vec2 screen_point(vec3 p) {
    vec4 clip = pc.view_proj * vec4(p, 1.0);
    return clip.xy / max(clip.w, 1e-4) * 0.5 * pc_viewport();
}

float edge_level(vec3 a, vec3 b, float radius, float max_level) {
    vec4 ca = pc.view_proj * vec4(a * radius, 1.0);
    vec4 cb = pc.view_proj * vec4(b * radius, 1.0);
    if (ca.w <= 1e-3 || cb.w <= 1e-3) {
        return max_level; // an endpoint at or behind the camera: no reliable projection
    }
    // The arc bulges beyond its chord: measure chord and midpoint legs.
    vec3 mid = normalize(a + b) * radius;
    float len = distance(screen_point(a * radius), screen_point(mid))
        + distance(screen_point(mid), screen_point(b * radius));
    float by_pixels = len / TARGET_EDGE_PIXELS;
    float by_cells = min(acos(clamp(dot(a, b), -1.0, 1.0)) * pc.cell_density * SEGMENTS_PER_CELL,
                         len / MIN_EDGE_PIXELS);
    return clamp(ceil(max(by_pixels, by_cells)), 1.0, max_level);
}

bool outside_view(vec3 center, float radius) {
    mat4 m = transpose(pc.view_proj);
    vec4 planes[5] = vec4[5](m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[3] - m[2]);
    for (int i = 0; i < 5; ++i) {
        if (dot(planes[i], vec4(center, 1.0)) < -radius * length(planes[i].xyz)) {
            return true;
        }
    }
    return false;
}

void main() {
    out_position[gl_InvocationID] = in_position[gl_InvocationID];
    if (gl_InvocationID == 0) {
        // Decoded once per patch instead of once per generated vertex.
        p_constants = crystal_constants();
        float max_level = float(pc_tess_level());
        if (!ADAPTIVE) {
            gl_TessLevelOuter[0] = max_level;
            gl_TessLevelOuter[1] = max_level;
            gl_TessLevelOuter[2] = max_level;
            gl_TessLevelInner[0] = max_level;
            return;
        }
        // The crystal lies within 1 + displacement (edge distance stays below 1).
        float radius = 1.0 + pc.displacement;
        vec3 p0 = in_position[0], p1 = in_position[1], p2 = in_position[2];
        // A bounding sphere of everything the patch can become: the cap of the unit sphere
        // around its centre, pushed out to at most `radius`.
        vec3 center = normalize(p0 + p1 + p2);
        float cos_cap = min(min(dot(center, p0), dot(center, p1)), dot(center, p2));
        float bound = sqrt(max(1.0 + radius * radius - 2.0 * radius * cos_cap,
                               2.0 * radius * radius * (1.0 - cos_cap)));
        if (outside_view(center * radius, bound)) {
            gl_TessLevelOuter[0] = 0.0;
            gl_TessLevelOuter[1] = 0.0;
            gl_TessLevelOuter[2] = 0.0;
            gl_TessLevelInner[0] = 0.0;
            return;
        }
        // Outer level i belongs to the edge opposite vertex i.
        float l0 = edge_level(p1, p2, radius, max_level);
        float l1 = edge_level(p2, p0, radius, max_level);
        float l2 = edge_level(p0, p1, radius, max_level);
        gl_TessLevelOuter[0] = l0;
        gl_TessLevelOuter[1] = l1;
        gl_TessLevelOuter[2] = l2;
        gl_TessLevelInner[0] = max(max(l0, l1), l2);
    }
}
