#version 450
// Gouraud: lit per vertex with the vertex normal; the (clamped) colours are interpolated
// perspective-correctly, with the vertex colour (if any) in the vertex's coefficients. Two-sided
// lighting computes both colours here. The passes (when
// compiled in): world position and normal interpolated, each term per vertex, interpolated.
// Twin: src/reference/program/gouraud.rs (vertex).
#include "interface.glsl"
#include "shading.glsl"

layout(location = 0) in vec3 in_position;  // object space
layout(location = 1) in vec3 in_normal;    // object space
layout(location = 2) in vec3 in_color;     // binding 1: the vertex colour

layout(location = 0) out vec4 out_front;
layout(location = 1) out vec4 out_back;
#ifdef PASS_GEOMETRY
layout(location = 2) out vec3 out_p_world;
layout(location = 3) out vec3 out_n_world;
#endif
#ifdef PASS_TERMS
layout(location = 4) out vec3 out_front_terms[4];  // emissive, ambient, diffuse, specular
layout(location = 8) out vec3 out_back_terms[4];
#endif

void main() {
    vec4 p_world = object.model * vec4(in_position, 1.0);
    vec3 n_world = normalize(object.normal_matrix * in_normal);
    vec3 v = view_vector(p_world.xyz);
    Terms front;
    Terms back;
    out_front = vec4(saturate(shade_terms(object.material, object.vertex_color, in_color, p_world.xyz, n_world, v, front)), 1.0);
    if (has_flag(FLAG_TWO_SIDED)) {
        out_back = vec4(saturate(shade_terms(object.material, object.vertex_color, in_color, p_world.xyz, -n_world, v, back)), 1.0);
    } else {
        out_back = out_front;
        back = front;
    }
#ifdef PASS_GEOMETRY
    out_p_world = p_world.xyz;
    out_n_world = n_world;
#endif
#ifdef PASS_TERMS
    out_front_terms = vec3[4](front.emissive, front.ambient, front.diffuse, front.specular);
    out_back_terms = vec3[4](back.emissive, back.ambient, back.diffuse, back.specular);
#endif
    gl_Position = frame.view_proj * p_world;
}
