// What every fragment stage writes: its linear-light colour, encoded as the attachment needs
// (OUTPUT_ENCODING, spec_constants.glsl). Alpha is never encoded.
#ifndef OUTPUT_GLSL
#define OUTPUT_GLSL
#include "spec_constants.glsl"
#include "color.glsl"

layout(location = 0) out vec4 out_color;

void write_output(vec4 linear_color) {
    out_color = OUTPUT_ENCODING == OUTPUT_SRGB
        ? vec4(linear_to_srgb(linear_color.rgb), linear_color.a)
        : linear_color;
}

#endif
