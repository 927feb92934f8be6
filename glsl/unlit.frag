#version 450
// Benchmark baseline: the material's diffuse colour, unlit.
#include "interface.glsl"

layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(row.material.diffuse, 1.0);
}
