#version 450
// Phong: the interpolated normal is renormalised and the model evaluated per fragment, with the
// interpolated vertex colour (perspective-correct, as the normal); the
// passes (when compiled in) from the same position, normal and evaluation.
// Twin: src/reference/program/phong.rs (Phong::fragment).
#include "interface.glsl"
#include "shading.glsl"
#include "passes.glsl"

layout(location = 0) in vec3 in_p_world;
layout(location = 1) in vec3 in_n_world;
layout(location = 2) in vec3 in_color;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 n = normalize(in_n_world);
    if (has_flag(FLAG_TWO_SIDED) && !gl_FrontFacing) {
        n = -n;
    }
    vec3 v = view_vector(in_p_world);
    Terms terms;
    out_color = vec4(saturate(shade_terms(object.material, object.vertex_color, in_color, in_p_world, n, v, terms)), 1.0);
#ifdef PASS_GEOMETRY
    write_geometry(in_p_world, n);
#endif
#ifdef PASS_TERMS
    write_terms(terms.emissive, terms.ambient, terms.diffuse, terms.specular);
#endif
}
