#version 450 core
// Lambert with a headlight plus a sky/ground hemisphere ambient (world is z-up), in linear light;
// the default framebuffer is not sRGB, so the output is gamma-encoded here.
in vec3 v_worldPos;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;

uniform vec4 u_baseColor;
uniform bool u_hasTexture;
uniform sampler2D u_texture;  // sRGB internal format: samples are linear
uniform vec3 u_eye;
uniform vec3 u_sky;
uniform vec3 u_ground;
uniform float u_headlight;

out vec4 o_color;

void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;  // double-sided materials light their back faces too
  vec3 toEye = normalize(u_eye - v_worldPos);
  vec4 albedo = u_baseColor * v_color;
  if (u_hasTexture) albedo *= texture(u_texture, v_uv);
  vec3 ambient = mix(u_ground, u_sky, 0.5 + 0.5 * n.z);
  vec3 light = 0.55 * ambient + vec3(u_headlight * max(dot(n, toEye), 0.0));
  vec3 linear = albedo.rgb * light;
  o_color = vec4(pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)), albedo.a);
}
