#version 450
// A full-screen triangle carrying the sky gradient. The gradient is linear in the image's
// y (top colour at the top edge, bottom colour at the bottom edge, in linear light), so the
// rasterizer's interpolation of the vertices' colours is exact and the colours are decoded
// three times per frame instead of in every fragment.
#include "background_push.glsl"
#include "color.glsl"
layout(location = 0) out vec3 out_color;
void main() {
    vec2 uv = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    // v runs from 0 at the top of the area to 1 at the bottom (2 at the triangle's far vertex); a
    // tile of a larger image maps it to the whole image's rows.
    vec3 top = unpack_color(bg.top_color);
    vec3 bottom = unpack_color(bg.bottom_color);
    out_color = top + (bottom - top) * (bg.rows_start + bg.rows_scale * uv.y);
    gl_Position = vec4(uv * 2.0 - 1.0, 1.0, 1.0);
}
