#version 450 core
// Fire particles: soft camera-facing discs generated from gl_InstanceID and a seed (no vertex
// buffer), born at the base, rising and shrinking over their life. Each disc of radius s is kept
// inside the cylinder (u_radius, u_height) above u_base, so the whole fire stays inside it.
uniform mat4 u_viewProj;
uniform vec3 u_camRight;  // world directions of the screen's right and up
uniform vec3 u_camUp;
uniform vec3 u_base;
uniform float u_height;
uniform float u_radius;
uniform float u_time;
uniform float u_intensity;
uniform uint u_seed;

out vec2 v_local;   // position in the disc, unit radius
out vec3 v_world;
out float v_alpha;  // life fade x intensity
out float v_rand;

uint hash(uint x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
float rnd(uint i, uint k) {
  return float(hash(hash(i * 0x9e3779b9u + u_seed) ^ (k * 0x85ebca6bu))) / 4294967296.0;
}

void main() {
  uint i = uint(gl_InstanceID);
  float r0 = rnd(i, 1u), r1 = rnd(i, 2u), r2 = rnd(i, 3u), r3 = rnd(i, 4u), r4 = rnd(i, 5u), r5 = rnd(i, 6u);
  // Buoyant flames rise at a speed ~ sqrt(g L), so the rise time of a particle grows with sqrt(L).
  float life = (0.45 + 0.35 * r1) * sqrt(max(u_height, 0.05));
  float u = fract(u_time / life + r0);
  float s = u_radius * (0.85 - 0.4 * u) * (0.8 + 0.4 * r2);
  s = min(min(s, 0.5 * u_height), u_radius);
  float zc = s + u * (u_height - 2.0 * s);
  // The flame narrows towards the top and sways; d + s <= radius keeps the disc in the cylinder.
  float dmax = (u_radius - s) * (1.0 - 0.6 * u);
  float ang = 6.2831853 * r3 + 1.3 * sin(u_time * (1.5 + r4) + 6.2831853 * r4);
  float d = dmax * sqrt(r5);
  vec3 c = u_base + vec3(d * cos(ang), d * sin(ang), zc);

  vec2 corner = vec2((gl_VertexID & 1) != 0 ? 1.0 : -1.0, (gl_VertexID & 2) != 0 ? 1.0 : -1.0);
  vec3 world = c + s * (corner.x * u_camRight + corner.y * u_camUp);
  v_local = corner;
  v_world = world;
  v_alpha = u_intensity * smoothstep(0.0, 0.08, u) * pow(1.0 - u, 0.7);
  v_rand = r4;
  gl_Position = u_viewProj * vec4(world, 1.0);
}
