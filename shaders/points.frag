#version 450 core
// Unlit square points; colours are already display-encoded (sRGB), so they are written as they are.
in vec4 v_color;
out vec4 o_color;

void main() { o_color = v_color; }
