#version 450 core
// Unlit line segments with per-vertex colours or one colour for all (markers).
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_color;

uniform mat4 u_mvp;
uniform bool u_useColor;
uniform vec4 u_color;

out vec4 v_color;

void main() {
  gl_Position = u_mvp * vec4(a_position, 1.0);
  v_color = u_useColor ? u_color : a_color;
}
