#version 450
// A full-screen triangle; v runs from 0 at the top of the image to 1 at the bottom.
layout(location = 0) out float out_v;
void main() {
    vec2 uv = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    out_v = uv.y;
    gl_Position = vec4(uv * 2.0 - 1.0, 1.0, 1.0);
}
