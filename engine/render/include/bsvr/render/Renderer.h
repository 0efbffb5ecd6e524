// engine/render: the OpenGL 4.5 core renderer — GPU copies of meshes, models, point clouds and line
// sets behind typed handles, and a per-frame API (beginFrame / draw... / endFrame / readPixels).
// Meshes get a simple lit look: Lambert from a headlight plus a fixed sky/ground hemisphere ambient,
// baseColor factor x texture (sRGB, mipmapped) x vertex colour, gamma-encoded output. Points and lines
// are unlit. Rendering is deterministic on llvmpipe (no MSAA unless asked for), so tests can compare
// images. All GL state and calls are private to engine/render.
//
// Effects (fire and smoke) are drawn immediately, like everything else, and are transparent, so the
// order within a frame matters: first every opaque draw (meshes, models, clouds, lines), then
// drawFlame() for each fire, then drawSmokeLayer() for each layer, then endFrame(). Flames are
// depth-tested against what is already drawn but write no depth; a smoke layer reads the depth
// buffer as it is when called (a copy of it), so opaque geometry drawn after it is not fogged and
// flames drawn after it are not dimmed. With that order a fire behind or inside a dense layer is
// dimmed as if it sat on the surface behind it. Effect parameters that are not finite or out of
// range are programmer errors (BSVR_ASSERT), as for the rest of the per-frame API.
//
// Threading and lifetime: a Renderer belongs to one Context, which must outlive it; every call makes
// that context current first (cheap when it already is). Handles are only meaningful for the
// renderer that issued them; a released or foreign handle is ignored by draw() and reported by valid().
#pragma once
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "bsvr/core/Image.h"
#include "bsvr/core/Mesh.h"
#include "bsvr/core/PointCloud.h"
#include "bsvr/core/Result.h"
#include "bsvr/render/Camera.h"
#include "bsvr/render/Context.h"

namespace bsvr::render {

// Opaque handles; id 0 is "no object". They are not GL names.
struct MeshHandle {
  std::uint32_t id = 0;
  bool operator==(const MeshHandle&) const = default;
};
struct ModelHandle {
  std::uint32_t id = 0;
  bool operator==(const ModelHandle&) const = default;
};
struct CloudHandle {
  std::uint32_t id = 0;
  bool operator==(const CloudHandle&) const = default;
};
struct LinesHandle {
  std::uint32_t id = 0;
  bool operator==(const LinesHandle&) const = default;
};

enum class PointColoring {
  Auto,       // the cloud's colours when it has them, else the height ramp
  Uniform,    // PointStyle::color for every point
  HeightRamp  // blue -> green -> yellow -> red over the cloud's z range (its own frame)
};

struct PointStyle {
  float sizePixels = 2.0f;  // used when attenuate is false
  // With attenuate, each point covers `worldSize` metres at its distance (perspective), clamped to
  // [minPixels, maxPixels].
  bool attenuate = false;
  float worldSize = 0.05f;
  float minPixels = 1.0f;
  float maxPixels = 64.0f;
  PointColoring coloring = PointColoring::Auto;
  glm::vec4 color{1.0f};  // for PointColoring::Uniform (sRGB-encoded like the cloud colours)
};

struct CloudUploadOptions {
  // Reorders points along a Morton (Z-order) curve: nearby points are rasterised together, which is
  // much faster on llvmpipe. The order of points in a cloud carries no meaning for drawing.
  bool mortonSort = true;
};

struct RendererOptions {
  int msaaSamples = 0;  // 0 = off (deterministic); 2/4/8 render into a multisampled buffer
  glm::vec3 skyColor{0.62f, 0.68f, 0.78f};     // hemisphere ambient from above (linear)
  glm::vec3 groundColor{0.28f, 0.25f, 0.22f};  // hemisphere ambient from below (linear)
  float headlight = 0.6f;                      // Lambert weight of the light at the eye
};

// A fire, drawn as a deterministic set of camera-facing soft particles (generated on the GPU from
// `seed`) with a procedural flame shader: value-noise fbm rising with time, yellow-white core to
// orange-red edges, alpha falling off towards the edges and the top; premultiplied blending.
// Everything it touches lies inside the vertical cylinder of `radius` around `position` between
// position.z and position.z + height, so it can be placed against walls knowingly.
struct FlameStyle {
  glm::vec3 position{0.0f};  // base centre of the flames (world, metres)
  float height = 1.0f;       // flame height (m), e.g. Heskestad's L = 0.235 Q^(2/5) - 1.02 D; >= 0
  float radius = 0.3f;       // radius of the flame base (m), e.g. half the fire diameter; >= 0
  float time = 0.0f;         // s; animates the flicker (same time, same image); a float on the GPU, so
                             // flicker stays smooth up to ~1e4 s: pass time since ignition
  float intensity = 1.0f;    // 0..1, scales emission and opacity (0 draws nothing)
  std::uint32_t seed = 1;    // picks the particle set: fires with different seeds do not flicker alike
  int particles = 48;        // 1..1024
};

// A hot smoke layer: an axis-aligned box (room extent in x/y, z from the layer interface to the
// ceiling) of uniform extinction coefficient K. Along each view ray the layer's opacity is
// 1 - exp(-K L), L = the length of the ray inside the box up to the first opaque surface (read from
// the depth buffer), and the pixel becomes mix(scene, color, opacity). Works with the camera inside.
struct SmokeLayerStyle {
  glm::vec3 boxMin{0.0f};           // world, metres; boxMin <= boxMax per axis (an empty box draws nothing)
  glm::vec3 boxMax{0.0f};
  float extinction = 0.0f;          // K in 1/m (Km * soot density), >= 0
  glm::vec3 color{0.2f, 0.2f, 0.2f};  // display-encoded 0..1 like the clear colour; dark grey
};

struct FrameStats {
  std::size_t drawCalls = 0;
  std::size_t triangles = 0;
  std::size_t points = 0;
  std::size_t lineSegments = 0;
};

class Renderer {
 public:
  // Compiles the shaders; fails with a clear message when the context is older than GL 4.5 core,
  // when a GL function is missing, or when a shader does not compile/link.
  static core::Result<std::unique_ptr<Renderer>> create(Context& context,
                                                        const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // --- resources ---
  // Fails for an invalid mesh (Mesh::validate) or a texture that is not 1-4 channels. Missing
  // normals are computed; missing UVs / colours default to 0 / white.
  core::Result<MeshHandle> upload(const core::Mesh& mesh);
  // Uploads every mesh of the model once and remembers every node's world transform.
  core::Result<ModelHandle> upload(const core::Model& model);
  core::Result<CloudHandle> upload(const core::PointCloud& cloud, const CloudUploadOptions& options = {});
  // segmentEndpoints holds 2 points per segment; colors is empty (white), one per endpoint or one per
  // segment.
  core::Result<LinesHandle> uploadLines(const std::vector<glm::vec3>& segmentEndpoints,
                                        const std::vector<glm::u8vec4>& colors = {});

  bool valid(MeshHandle h) const;
  bool valid(ModelHandle h) const;
  bool valid(CloudHandle h) const;
  bool valid(LinesHandle h) const;
  void release(MeshHandle h);
  void release(ModelHandle h);  // also releases the model's meshes
  void release(CloudHandle h);
  void release(LinesHandle h);

  // --- per frame ---
  // Sets the viewport to the context size, clears colour (linear 0..1, written as is) and depth.
  void beginFrame(const Camera& camera, const glm::vec4& clearColor = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  // Same with explicit matrices (e.g. projectionFromIntrinsics / viewFromCameraPose in
  // PinholeProjection.h); the headlight sits at the eye implied by `view`.
  void beginFrame(const glm::mat4& view, const glm::mat4& projection,
                  const glm::vec4& clearColor = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  void draw(MeshHandle mesh, const glm::mat4& model = glm::mat4(1.0f));
  void draw(ModelHandle model, const glm::mat4& transform = glm::mat4(1.0f));
  void draw(CloudHandle cloud, const glm::mat4& model = glm::mat4(1.0f), const PointStyle& style = {});
  void draw(LinesHandle lines, const glm::mat4& model = glm::mat4(1.0f));
  // A 3-axis cross of half-length `size` metres at `position`, in one colour (debugging aid).
  void drawMarker(const glm::vec3& position, float size, const glm::u8vec4& color);
  // Transparent effects; call them after every opaque draw of the frame (see the top of this file).
  void drawFlame(const FlameStyle& style);
  void drawSmokeLayer(const SmokeLayerStyle& style);
  // Resolves multisampling; the frame can then be read back or presented with Context::swapBuffers().
  void endFrame();
  // Blocks until every command so far has finished executing (benchmarks).
  void finish();
  // The finished frame as RGB8, top row first. Call after endFrame() and before swapBuffers().
  core::ImageU8 readPixels();
  // The finished frame's depth as linear metres along the optical axis (the eye's -z), top row
  // first, computed in double from the depth buffer with the frame's projection; 0 where nothing was
  // drawn. Call after endFrame() and before swapBuffers(). With MSAA one sample per pixel
  // is used (not necessarily at the pixel centre).
  core::ImageF readDepth();

  const FrameStats& stats() const;  // of the current / last frame
  Context& context() { return m_context; }

  struct Impl;  // GL state, private to engine/render

 private:
  explicit Renderer(Context& context);
  void beginFrameImpl(const glm::mat4& view, const glm::mat4& projection, const glm::vec3& eye,
                      const glm::vec4& clearColor);
  Context& m_context;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace bsvr::render
