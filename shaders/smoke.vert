#version 450 core
// One triangle covering the viewport; the smoke fragment shader does the ray-box maths per pixel, so
// the camera may be anywhere, inside the box included, with no near-plane clipping of box faces.
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
