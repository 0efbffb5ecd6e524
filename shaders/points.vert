#version 450 core
// Points: fixed pixel size, or a world-space size projected to pixels and clamped.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_color;

uniform mat4 u_mvp;
uniform int u_coloring;  // 0 = per-point colour, 1 = uniform, 2 = height ramp
uniform vec4 u_color;
uniform vec2 u_zRange;   // cloud z min, max (its own frame) for the ramp
uniform bool u_attenuate;
uniform float u_sizePixels;
uniform float u_worldSize;
uniform float u_pixelsPerUnit;  // projection[1][1] * viewport height / 2
uniform vec2 u_sizeClamp;

out vec4 v_color;

vec3 ramp(float t) {
  // blue -> cyan -> green -> yellow -> red
  t = clamp(t, 0.0, 1.0);
  vec3 c = clamp(vec3(4.0 * t - 2.0, 2.0 - abs(4.0 * t - 2.0), 2.0 - 4.0 * t), 0.0, 1.0);
  return c;
}

void main() {
  gl_Position = u_mvp * vec4(a_position, 1.0);
  if (u_attenuate) {
    float px = u_worldSize * u_pixelsPerUnit / max(gl_Position.w, 1e-6);
    gl_PointSize = clamp(px, u_sizeClamp.x, u_sizeClamp.y);
  } else {
    gl_PointSize = u_sizePixels;
  }
  if (u_coloring == 0) {
    v_color = a_color;
  } else if (u_coloring == 1) {
    v_color = u_color;
  } else {
    float span = max(u_zRange.y - u_zRange.x, 1e-6);
    v_color = vec4(ramp((a_position.z - u_zRange.x) / span), 1.0);
  }
}
