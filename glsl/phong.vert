#version 450
// Phong: world position, unit world normal and the vertex colour go to the fragment stage to be
// interpolated.
// Twin: src/reference/program/phong.rs (vertex).
#include "interface.glsl"

layout(location = 0) in vec3 in_position;  // object space
layout(location = 1) in vec3 in_normal;    // object space
layout(location = 2) in vec3 in_color;     // binding 1: the vertex colour

layout(location = 0) out vec3 out_p_world;
layout(location = 1) out vec3 out_n_world;
layout(location = 2) out vec3 out_color;

void main() {
    vec4 p_world = object.model * vec4(in_position, 1.0);
    out_p_world = p_world.xyz;
    out_n_world = normalize(object.normal_matrix * in_normal);
    // Without colours the input is dead (not fetched) and the fragment stage never reads it.
    out_color = has_flag(FLAG_VERTEX_COLORS) ? in_color : vec3(1.0);
    gl_Position = frame.view_proj * p_world;
}
