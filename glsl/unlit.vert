#version 450
// Benchmark baseline: the same vertex transform as the shading pipelines, no lighting.
#include "interface.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

void main() {
    gl_Position = frame.view_proj * (object.model * vec4(in_position, 1.0));
}
