#version 450
// Faceted: the provoking vertex's colour, front or back by the triangle's facing.
layout(location = 0) flat in vec4 in_front;
layout(location = 1) flat in vec4 in_back;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = gl_FrontFacing ? in_front : in_back;
}
