#version 450
// Gouraud: the interpolated vertex colour, front or back by the triangle's facing.
layout(location = 0) in vec4 in_front;
layout(location = 1) in vec4 in_back;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = gl_FrontFacing ? in_front : in_back;
}
