#version 450
// Tessellated path: passes the icosahedron's control points (on the unit sphere) through.
layout(location = 0) in vec3 in_position;
layout(location = 0) out vec3 out_position;
void main() {
    out_position = in_position;
}
