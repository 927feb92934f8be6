#version 450
// Gouraud: the interpolated vertex colour, front or back by the triangle's facing; the passes
// (when compiled in) from the interpolated position, renormalised normal and terms.
// Twin: src/reference/program/gouraud.rs (Gouraud::fragment, which reads stages.rs color_fragment).
#include "interface.glsl"
#include "passes.glsl"

layout(location = 0) in vec4 in_front;
layout(location = 1) in vec4 in_back;
#ifdef PASS_GEOMETRY
layout(location = 2) in vec3 in_p_world;
layout(location = 3) in vec3 in_n_world;
#endif
#ifdef PASS_TERMS
layout(location = 4) in vec3 in_front_terms[4];
layout(location = 8) in vec3 in_back_terms[4];
#endif
layout(location = 0) out vec4 out_color;

void main() {
    out_color = gl_FrontFacing ? in_front : in_back;
#ifdef PASS_GEOMETRY
    vec3 n = normalize(in_n_world);
    if (has_flag(FLAG_TWO_SIDED) && !gl_FrontFacing) {
        n = -n;
    }
    write_geometry(in_p_world, n);
#endif
#ifdef PASS_TERMS
    if (gl_FrontFacing) {
        write_terms(in_front_terms[0], in_front_terms[1], in_front_terms[2], in_front_terms[3]);
    } else {
        write_terms(in_back_terms[0], in_back_terms[1], in_back_terms[2], in_back_terms[3]);
    }
#endif
}
