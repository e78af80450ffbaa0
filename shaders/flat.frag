#version 450
// The benchmark's baseline: the crystal's geometry and pipeline state with a flat colour.
#include "push_constants.glsl"
#include "crystal_varyings.glsl"
#include "output.glsl"
void main() {
    // `keep` is 0 (every input read is >= 0 or finite); it consumes the varyings the default
    // crystal stage consumes in the same colour mode, so the vertex work is the crystal's own.
    float keep = min(sum_abs(v_position), 0.0) + read_candidates()
        + min(sum_abs(v_specular_color) + sum_abs(v_light_color) + sum_abs(v_ambient_color)
                  + sum_abs(v_light_dir),
              0.0)
        + (COLOR_MODE == COLOR_MODE_NOISE ? min(sum_abs(v_base_color), 0.0) : 0.0);
    write_output(vec4(v_albedo, 0.8 + keep));
}
