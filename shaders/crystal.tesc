#version 450
#include "push_constants.glsl"
layout(vertices = 3) out;
layout(location = 0) in vec3 in_position[];
layout(location = 0) out vec3 out_position[];
void main() {
    out_position[gl_InvocationID] = in_position[gl_InvocationID];
    if (gl_InvocationID == 0) {
        float level = float(pc_tess_level());
        gl_TessLevelOuter[0] = level;
        gl_TessLevelOuter[1] = level;
        gl_TessLevelOuter[2] = level;
        gl_TessLevelInner[0] = level;
    }
}
