#version 450
// Faceted: each triangle is lit once, at its centroid, with its geometric normal, in the
// vertex stage; the colour is `flat`, so the provoking (first) vertex gives the whole
// triangle one colour. Every vertex of a triangle carries the same centroid, face normal and
// vertex colour (the mean of the triangle's three: the colour at the centroid, where it is lit).
// The passes (when compiled in): the face normal and the terms flat too, but the position is
// the surface point's, interpolated.
// Twin: src/reference/program/faceted.rs (Faceted::vertex_stage: flat_outputs, position).
#include "interface.glsl"
#include "shading.glsl"

layout(location = 0) in vec3 in_position;     // object space
layout(location = 1) in vec3 in_centroid;     // object space, the triangle's centroid
layout(location = 2) in vec3 in_face_normal;  // object space, cross(p1 - p0, p2 - p0)
layout(location = 3) in vec3 in_color;        // binding 1: the mean of the triangle's vertex colours

layout(location = 0) flat out vec4 out_front;
layout(location = 1) flat out vec4 out_back;
#ifdef PASS_GEOMETRY
layout(location = 2) out vec3 out_p_world;
layout(location = 3) flat out vec3 out_n_world;
#endif
#ifdef PASS_TERMS
layout(location = 4) flat out vec3 out_front_terms[4];  // emissive, ambient, diffuse, specular
layout(location = 8) flat out vec3 out_back_terms[4];
#endif

void main() {
    vec3 p_world = (object.model * vec4(in_centroid, 1.0)).xyz;
    vec3 n_world = normalize(object.normal_matrix * in_face_normal);
    vec3 v = view_vector(p_world);
    Terms front;
    Terms back;
    out_front = vec4(saturate(shade_terms(object.material, object.vertex_color, in_color, p_world, n_world, v, front)), 1.0);
    if (has_flag(FLAG_TWO_SIDED)) {
        out_back = vec4(saturate(shade_terms(object.material, object.vertex_color, in_color, p_world, -n_world, v, back)), 1.0);
    } else {
        out_back = out_front;
        back = front;
    }
    vec4 position = object.model * vec4(in_position, 1.0);
#ifdef PASS_GEOMETRY
    out_p_world = position.xyz;
    out_n_world = n_world;
#endif
#ifdef PASS_TERMS
    out_front_terms = vec3[4](front.emissive, front.ambient, front.diffuse, front.specular);
    out_back_terms = vec3[4](back.emissive, back.ambient, back.diffuse, back.specular);
#endif
    gl_Position = frame.view_proj * position;
}
