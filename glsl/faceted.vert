#version 450
// Faceted: each triangle is lit once, at its centroid, with its geometric normal, in the
// vertex stage; the colour is `flat`, so the provoking (first) vertex gives the whole
// triangle one colour. Every vertex of a triangle carries the same centroid and face normal.
// Twin: src/reference/stages.rs (faceted_vertex).
#include "interface.glsl"
#include "shading.glsl"

layout(location = 0) in vec3 in_position;     // object space
layout(location = 1) in vec3 in_centroid;     // object space, the triangle's centroid
layout(location = 2) in vec3 in_face_normal;  // object space, cross(p1 - p0, p2 - p0)

layout(location = 0) flat out vec4 out_front;
layout(location = 1) flat out vec4 out_back;

void main() {
    vec3 p_world = (object.model * vec4(in_centroid, 1.0)).xyz;
    vec3 n_world = normalize(object.normal_matrix * in_face_normal);
    vec3 v = view_vector(p_world);
    out_front = vec4(saturate(shade(object.material, p_world, n_world, v)), 1.0);
    out_back = has_flag(FLAG_TWO_SIDED) ? vec4(saturate(shade(object.material, p_world, -n_world, v)), 1.0) : out_front;
    gl_Position = frame.view_proj * (object.model * vec4(in_position, 1.0));
}
