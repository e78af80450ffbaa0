#version 450
// The benchmark's baseline: the crystal's geometry and pipeline state with a flat colour.
#include "push_constants.glsl"
#include "crystal_varyings.glsl"
layout(location = 0) out vec4 out_color;
void main() {
    // Every input read here is >= 0 or finite, so `keep` is 0; it keeps all the crystal's
    // varyings consumed, so the vertex work is the crystal's own.
    float keep = min(abs(v_object.x) + abs(v_sphere.x), 0.0)
        + min(abs(float(v_cell.x)) + abs(v_values.x), 0.0)
        + min(abs(v_plane01.x) + abs(v_plane02.x) + abs(v_plane03.x), 0.0)
        + min(abs(v_plane12.x) + abs(v_plane13.x) + abs(v_plane23.x), 0.0)
        + min(v_base_color.x + v_specular_color.x + v_light_color.x + v_ambient_color.x, 0.0)
        + min(abs(v_light_dir.x), 0.0);
    out_color = vec4(v_main_color, 0.8 + keep);
}
