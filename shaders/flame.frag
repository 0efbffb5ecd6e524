#version 450 core
// Procedural flame: 3-D value-noise fbm in a frame that rises with the flames (so the texture streams
// upwards and flickers with time), a heat value from the disc falloff, the noise and the height, and
// a black-body-like ramp (dark red -> orange -> yellow-white, always R >= G >= B). Output is
// premultiplied ("over" with glBlendFunc(ONE, ONE_MINUS_SRC_ALPHA)): stacked particles converge to
// the ramp colour instead of saturating to white.
in vec2 v_local;
in vec3 v_world;
in float v_alpha;
in float v_rand;

uniform vec3 u_base;
uniform float u_height;
uniform float u_radius;
uniform float u_time;
uniform float u_rise;  // upward speed of the noise (m/s)

out vec4 o_color;

float hash3(vec3 p) {
  p = fract(p * vec3(0.1031, 0.1030, 0.0973));
  p += dot(p, p.yxz + 33.33);
  return fract((p.x + p.y) * p.z);
}
float valueNoise(vec3 p) {
  vec3 i = floor(p);
  vec3 f = fract(p);
  f = f * f * (3.0 - 2.0 * f);
  float n000 = hash3(i), n100 = hash3(i + vec3(1, 0, 0)), n010 = hash3(i + vec3(0, 1, 0)), n110 = hash3(i + vec3(1, 1, 0));
  float n001 = hash3(i + vec3(0, 0, 1)), n101 = hash3(i + vec3(1, 0, 1)), n011 = hash3(i + vec3(0, 1, 1)), n111 = hash3(i + vec3(1, 1, 1));
  return mix(mix(mix(n000, n100, f.x), mix(n010, n110, f.x), f.y), mix(mix(n001, n101, f.x), mix(n011, n111, f.x), f.y), f.z);
}
float fbm(vec3 p) {
  float sum = 0.0, amp = 0.5;
  for (int o = 0; o < 4; ++o) {
    sum += amp * valueNoise(p);
    p = p * 2.03 + vec3(1.7, 9.2, 3.1);
    amp *= 0.5;
  }
  return sum / 0.9375;
}
vec3 ramp(float t) {
  return vec3(clamp(1.6 * t, 0.0, 1.0), clamp(1.6 * t - 0.55, 0.0, 0.9), clamp(1.4 * t - 0.85, 0.0, 0.55));
}

void main() {
  float r2 = dot(v_local, v_local);
  if (r2 >= 1.0) discard;
  float scale = 2.5 / max(u_radius, 0.05);
  vec3 rel = v_world - u_base;
  vec3 q = vec3(rel.xy * scale, (rel.z - u_rise * u_time) * scale * 0.6) + vec3(0.0, 0.0, 17.0 * v_rand);
  float n = fbm(q);
  float falloff = 1.0 - r2;
  float heightFrac = clamp(rel.z / max(u_height, 1e-4), 0.0, 1.0);
  float heat = falloff * (0.65 + 0.9 * n) * (1.0 - 0.7 * heightFrac);
  float a = clamp(1.4 * v_alpha * falloff * smoothstep(0.15, 0.6, n + 0.45 * (1.0 - heightFrac)), 0.0, 1.0);
  o_color = vec4(ramp(heat) * a, a);
}
