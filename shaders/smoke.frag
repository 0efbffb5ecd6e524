#version 450 core
// A uniform smoke layer in an axis-aligned box: the view ray of this pixel is intersected with the
// box (slabs) and cut at the first opaque surface (from a copy of the depth buffer); the layer's
// opacity is Beer-Lambert, 1 - exp(-K L). Blended with glBlendFunc(SRC_ALPHA, ONE_MINUS_SRC_ALPHA).
uniform mat4 u_invViewProj;
uniform vec3 u_eye;
uniform bool u_ortho;     // orthographic rays start on the near plane, perspective ones at the eye
uniform vec2 u_viewport;  // width, height in pixels
uniform sampler2D u_depth;
uniform vec3 u_boxMin;
uniform vec3 u_boxMax;
uniform float u_extinction;
uniform vec3 u_color;

out vec4 o_color;

vec3 unproject(vec2 ndc, float z) {
  vec4 p = u_invViewProj * vec4(ndc, z, 1.0);
  return p.xyz / p.w;
}

void main() {
  vec2 ndc = gl_FragCoord.xy / u_viewport * 2.0 - 1.0;
  float depth = texelFetch(u_depth, ivec2(gl_FragCoord.xy), 0).r;
  vec3 pNear = unproject(ndc, -1.0);
  vec3 pFar = unproject(ndc, 1.0);
  vec3 origin = u_ortho ? pNear : u_eye;
  vec3 dir = normalize(pFar - origin);
  // Nothing drawn there (depth 1): the ray runs to infinity.
  float tScene = depth < 1.0 ? dot(unproject(ndc, 2.0 * depth - 1.0) - origin, dir) : 3.0e38;
  // A zero direction component would give 0 * inf = NaN for a ray starting on a slab plane.
  vec3 safeDir = vec3(abs(dir.x) < 1e-20 ? 1e-20 : dir.x, abs(dir.y) < 1e-20 ? 1e-20 : dir.y,
                      abs(dir.z) < 1e-20 ? 1e-20 : dir.z);
  vec3 t0 = (u_boxMin - origin) / safeDir;
  vec3 t1 = (u_boxMax - origin) / safeDir;
  vec3 tMin = min(t0, t1), tMax = max(t0, t1);
  float enter = max(max(max(tMin.x, tMin.y), tMin.z), 0.0);
  float exit = min(min(min(tMax.x, tMax.y), tMax.z), tScene);
  float len = exit - enter;
  if (!(len > 0.0)) discard;
  o_color = vec4(u_color, 1.0 - exp(-u_extinction * len));
}
