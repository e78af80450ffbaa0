// The ray tree over the crystal's mesh that a gem's rays meet after the first hit: the words
// `src/core/bvh.rs` flattens (`Bvh::gpu_words`: a header, nodes of two child boxes, triangles
// as v0, e1, e2 with a payload in their w), walked nearest child first. The GPU mirror of
// `Bvh::closest`; `tests/gem.rs` checks the GPU's images against the CPU's.
#ifndef BVH_GLSL
#define BVH_GLSL

layout(std430, set = 1, binding = 0) readonly buffer GemBvh {
    vec4 words[];
} gem_bvh;

const uint BVH_LEAF = 0x80000000u;
// bvh::MAX_DEPTH: no tree is deeper, so the stack never holds more.
const int BVH_MAX_DEPTH = 40;
const float BVH_EDGE_SLACK = 1e-6;
// Which crossings a ray takes (bvh::Side).
const int BVH_ANY = 0;
const int BVH_ENTERING = 1;
const int BVH_LEAVING = 2;

vec3 bvh_inverse_direction(vec3 d) {
    vec3 safe = mix(mix(vec3(1e-12), vec3(-1e-12), lessThan(d, vec3(0.0))), d,
                    greaterThan(abs(d), vec3(1e-12)));
    return 1.0 / safe;
}

// Where the ray enters the box within (t_min, t_max); 1e30 where it does not.
float bvh_box_entry(vec3 lo, vec3 hi, vec3 o, vec3 inv, float t_min, float t_max) {
    vec3 t0 = (lo - o) * inv;
    vec3 t1 = (hi - o) * inv;
    vec3 a = min(t0, t1);
    vec3 b = max(t0, t1);
    float near = max(max(max(a.x, a.y), a.z), t_min);
    float far = min(min(min(b.x, b.y), b.z), t_max);
    return near <= far ? near : 1e30;
}

// Moller-Trumbore for the triangle at word `w`, from `side`: the distance, or t_best as it was.
float bvh_triangle_hit(uint w, vec3 o, vec3 d, float t_min, float t_best, int side) {
    vec3 v0 = gem_bvh.words[w].xyz;
    vec3 e1 = gem_bvh.words[w + 1u].xyz;
    vec3 e2 = gem_bvh.words[w + 2u].xyz;
    vec3 p = cross(d, e2);
    float det = dot(e1, p);
    bool facing = side == BVH_ENTERING ? det > 1e-20
                : (side == BVH_LEAVING ? det < -1e-20 : abs(det) > 1e-20);
    if (!facing) {
        return t_best;
    }
    float inv = 1.0 / det;
    vec3 s = o - v0;
    float u = dot(s, p) * inv;
    vec3 q = cross(s, e1);
    float v = dot(d, q) * inv;
    float t = dot(e2, q) * inv;
    bool inside = u >= -BVH_EDGE_SLACK && u <= 1.0 + BVH_EDGE_SLACK && v >= -BVH_EDGE_SLACK
               && u + v <= 1.0 + BVH_EDGE_SLACK;
    return inside && t > t_min && t < t_best ? t : t_best;
}

// The payload of triangle `triangle` (the gem: its facet's bisector normal).
vec3 bvh_payload(uint triangle) {
    uint w = floatBitsToUint(gem_bvh.words[0].y) + 3u * triangle;
    return vec3(gem_bvh.words[w].w, gem_bvh.words[w + 1u].w, gem_bvh.words[w + 2u].w);
}

// The triangles of leaf `leaf` (a reference with the leaf bit): the nearest hit closer than
// t_best becomes the best.
void bvh_leaf(uint leaf, uint first_triangle, vec3 o, vec3 d, float t_min, int side,
              inout float t_best, inout uint triangle) {
    uint first = leaf & 0x00ffffffu;
    uint count = (leaf >> 24) & 0x7fu;
    for (uint i = first; i < first + count; ++i) {
        float t = bvh_triangle_hit(first_triangle + 3u * i, o, d, t_min, t_best, side);
        if (t < t_best) {
            t_best = t;
            triangle = i;
        }
    }
}

// The nearest triangle the ray o + t d meets from `side` for t in (t_min, t_max): its distance
// and index; false where there is none. With `any`, the first triangle met instead of the
// nearest (the same answer to whether there is one, sooner).
bool bvh_walk(vec3 o, vec3 d, float t_min, float t_max, int side, bool any, out float t_hit,
              out uint triangle) {
    vec3 inv = bvh_inverse_direction(d);
    uint first_triangle = floatBitsToUint(gem_bvh.words[0].y);
    float t_best = t_max;
    triangle = 0xffffffffu;
    uint stack[BVH_MAX_DEPTH];
    int top = 0;
    uint node = 0u;
    // Each node is visited at most once: the node count bounds the walk (and gives the loop a
    // condition, which the validation layers' GPU-assisted instrumentation needs to build a
    // control flow graph that Mesa accepts).
    uint nodes = floatBitsToUint(gem_bvh.words[0].x);
    for (uint visit = 0u; visit < nodes; ++visit) {
        uint base = 1u + 4u * node;
        vec4 w0 = gem_bvh.words[base];
        vec4 w1 = gem_bvh.words[base + 1u];
        vec4 w2 = gem_bvh.words[base + 2u];
        vec4 w3 = gem_bvh.words[base + 3u];
        uint ref0 = floatBitsToUint(w0.w);
        uint ref1 = floatBitsToUint(w1.w);
        float entry0 = bvh_box_entry(w0.xyz, w1.xyz, o, inv, t_min, t_best);
        float entry1 = bvh_box_entry(w2.xyz, w3.xyz, o, inv, t_min, t_best);
        // Leaves are met at once; only inner children go on the walk.
        if (entry0 < 1e30 && (ref0 & BVH_LEAF) != 0u) {
            bvh_leaf(ref0, first_triangle, o, d, t_min, side, t_best, triangle);
            entry0 = 1e30;
        }
        if (entry1 < 1e30 && (ref1 & BVH_LEAF) != 0u) {
            bvh_leaf(ref1, first_triangle, o, d, t_min, side, t_best, triangle);
            entry1 = 1e30;
        }
        if (any && triangle != 0xffffffffu) {
            break;
        }
        bool hit0 = entry0 < 1e30;
        bool hit1 = entry1 < 1e30;
        if (hit0 && hit1) {
            bool left_first = entry0 <= entry1;
            stack[top] = left_first ? ref1 : ref0;
            top += 1;
            node = left_first ? ref0 : ref1;
        } else if (hit0) {
            node = ref0;
        } else if (hit1) {
            node = ref1;
        } else {
            if (top == 0) {
                break;
            }
            top -= 1;
            node = stack[top];
        }
    }
    t_hit = t_best;
    return triangle != 0xffffffffu;
}

// The nearest triangle (bvh_walk).
bool bvh_closest(vec3 o, vec3 d, float t_min, float t_max, int side, out float t_hit,
                 out uint triangle) {
    return bvh_walk(o, d, t_min, t_max, side, false, t_hit, triangle);
}

#endif
