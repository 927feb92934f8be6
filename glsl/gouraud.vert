#version 450
// Gouraud: lit per vertex with the vertex normal; the (clamped) colours are interpolated
// perspective-correctly. Two-sided lighting computes both colours here.
// Twin: src/reference/stages.rs (gouraud_vertex).
#include "interface.glsl"
#include "shading.glsl"

layout(location = 0) in vec3 in_position;  // object space
layout(location = 1) in vec3 in_normal;    // object space

layout(location = 0) out vec4 out_front;
layout(location = 1) out vec4 out_back;

void main() {
    vec4 p_world = object.model * vec4(in_position, 1.0);
    vec3 n_world = normalize(object.normal_matrix * in_normal);
    vec3 v = view_vector(p_world.xyz);
    out_front = vec4(saturate(shade(object.material, p_world.xyz, n_world, v)), 1.0);
    out_back = has_flag(FLAG_TWO_SIDED) ? vec4(saturate(shade(object.material, p_world.xyz, -n_world, v)), 1.0) : out_front;
    gl_Position = frame.view_proj * p_world;
}
