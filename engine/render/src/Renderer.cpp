#include "bsvr/render/Renderer.h"

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>
#include <utility>

#include "GlFunctions.h"
#include "bsvr/core/Assert.h"
#include "bsvr/render/PinholeProjection.h"
#include "ShaderSources.h"

namespace bsvr::render {
namespace {

struct MeshVertex {
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec2 uv;
  glm::u8vec4 color;
};
static_assert(sizeof(MeshVertex) == 36);

struct PointVertex {
  glm::vec3 position;
  glm::u8vec4 color;
};
static_assert(sizeof(PointVertex) == 16);

struct LineVertex {
  glm::vec3 position;
  glm::u8vec4 color;
};

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  std::vector<GLuint> textures;
  struct Part {
    std::uint32_t first = 0, count = 0;
    int material = -1;
  };
  std::vector<Part> parts;
  std::vector<core::Material> materials;
  std::size_t triangles = 0;
};

struct GpuModel {
  std::vector<MeshHandle> meshes;  // owned
  std::vector<std::pair<MeshHandle, glm::mat4>> instances;
};

struct GpuCloud {
  GLuint vao = 0, vbo = 0;
  std::size_t count = 0;
  bool hasColors = false;
  glm::vec2 zRange{0.0f, 1.0f};
};

struct GpuLines {
  GLuint vao = 0, vbo = 0;
  std::size_t vertices = 0;
};

}  // namespace

struct Renderer::Impl {
  GlFunctions gl;
  RendererOptions options;

  struct MeshProgram {
    GLuint id = 0;
    GLint model, viewProj, normalMatrix, baseColor, hasTexture, texture, eye, sky, ground, headlight;
  } mesh;
  struct PointProgram {
    GLuint id = 0;
    GLint mvp, coloring, color, zRange, attenuate, sizePixels, worldSize, pixelsPerUnit, sizeClamp;
  } points;
  struct LineProgram {
    GLuint id = 0;
    GLint mvp, useColor, color;
  } lines;
  struct FlameProgram {
    GLuint id = 0;
    GLint viewProj, camRight, camUp, base, height, radius, time, intensity, seed, rise;
  } flame;
  struct SmokeProgram {
    GLuint id = 0;
    GLint invViewProj, eye, ortho, viewport, depth, boxMin, boxMax, extinction, color;
  } smoke;
  GLuint emptyVao = 0;  // effects generate their vertices from gl_VertexID / gl_InstanceID

  std::uint32_t nextId = 1;
  std::unordered_map<std::uint32_t, GpuMesh> meshes;
  std::unordered_map<std::uint32_t, GpuModel> models;
  std::unordered_map<std::uint32_t, GpuCloud> clouds;
  std::unordered_map<std::uint32_t, GpuLines> lineSets;
  GpuLines marker;

  // Multisampled target (only with options.msaaSamples > 0).
  GLuint msaaFbo = 0, msaaColor = 0, msaaDepth = 0;
  int msaaWidth = 0, msaaHeight = 0;
  // Single-sample depth copy for readDepth() with MSAA.
  GLuint depthFbo = 0, depthRb = 0;
  int depthWidth = 0, depthHeight = 0;
  // Copy of the frame's depth as a texture for drawSmokeLayer() (plus an FBO to blit into with MSAA).
  GLuint fxDepthTex = 0, fxDepthFbo = 0;
  int fxDepthWidth = 0, fxDepthHeight = 0;

  // Current frame.
  Camera camera;
  glm::mat4 viewProj{1.0f};
  glm::mat4 projection{1.0f};
  glm::mat4 view{1.0f};
  glm::vec3 eye{0.0f};
  int width = 1, height = 1;
  FrameStats stats;

  core::Result<GLuint> compile(GLenum type, const char* name) {
    const std::string_view src = shaderSource(name);
    if (src.empty()) return core::fail("render::Renderer::create(): shader {} is not embedded", name);
    GLuint s = gl.CreateShader(type);
    const GLchar* text = src.data();
    const GLint length = static_cast<GLint>(src.size());
    gl.ShaderSource(s, 1, &text, &length);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[4096] = {};
      gl.GetShaderInfoLog(s, sizeof(log), nullptr, log);
      gl.DeleteShader(s);
      return core::fail("render::Renderer::create(): shaders/{} does not compile: {}", name, log);
    }
    return s;
  }

  core::Result<GLuint> link(const char* vert, const char* frag) {
    auto vs = compile(GL_VERTEX_SHADER, vert);
    if (!vs) return vs.error();
    auto fs = compile(GL_FRAGMENT_SHADER, frag);
    if (!fs) {
      gl.DeleteShader(*vs);
      return fs.error();
    }
    GLuint p = gl.CreateProgram();
    gl.AttachShader(p, *vs);
    gl.AttachShader(p, *fs);
    gl.LinkProgram(p);
    gl.DeleteShader(*vs);
    gl.DeleteShader(*fs);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[4096] = {};
      gl.GetProgramInfoLog(p, sizeof(log), nullptr, log);
      gl.DeleteProgram(p);
      return core::fail("render::Renderer::create(): shaders/{} + {} do not link: {}", vert, frag, log);
    }
    return p;
  }

  GLint loc(GLuint program, const char* name) { return gl.GetUniformLocation(program, name); }

  core::Status createPrograms() {
    auto m = link("mesh.vert", "mesh.frag");
    if (!m) return m.error();
    mesh.id = *m;
    mesh.model = loc(mesh.id, "u_model");
    mesh.viewProj = loc(mesh.id, "u_viewProj");
    mesh.normalMatrix = loc(mesh.id, "u_normalMatrix");
    mesh.baseColor = loc(mesh.id, "u_baseColor");
    mesh.hasTexture = loc(mesh.id, "u_hasTexture");
    mesh.texture = loc(mesh.id, "u_texture");
    mesh.eye = loc(mesh.id, "u_eye");
    mesh.sky = loc(mesh.id, "u_sky");
    mesh.ground = loc(mesh.id, "u_ground");
    mesh.headlight = loc(mesh.id, "u_headlight");

    auto p = link("points.vert", "points.frag");
    if (!p) return p.error();
    points.id = *p;
    points.mvp = loc(points.id, "u_mvp");
    points.coloring = loc(points.id, "u_coloring");
    points.color = loc(points.id, "u_color");
    points.zRange = loc(points.id, "u_zRange");
    points.attenuate = loc(points.id, "u_attenuate");
    points.sizePixels = loc(points.id, "u_sizePixels");
    points.worldSize = loc(points.id, "u_worldSize");
    points.pixelsPerUnit = loc(points.id, "u_pixelsPerUnit");
    points.sizeClamp = loc(points.id, "u_sizeClamp");

    auto l = link("lines.vert", "lines.frag");
    if (!l) return l.error();
    lines.id = *l;
    lines.mvp = loc(lines.id, "u_mvp");
    lines.useColor = loc(lines.id, "u_useColor");
    lines.color = loc(lines.id, "u_color");

    auto f = link("flame.vert", "flame.frag");
    if (!f) return f.error();
    flame.id = *f;
    flame.viewProj = loc(flame.id, "u_viewProj");
    flame.camRight = loc(flame.id, "u_camRight");
    flame.camUp = loc(flame.id, "u_camUp");
    flame.base = loc(flame.id, "u_base");
    flame.height = loc(flame.id, "u_height");
    flame.radius = loc(flame.id, "u_radius");
    flame.time = loc(flame.id, "u_time");
    flame.intensity = loc(flame.id, "u_intensity");
    flame.seed = loc(flame.id, "u_seed");
    flame.rise = loc(flame.id, "u_rise");

    auto sm = link("smoke.vert", "smoke.frag");
    if (!sm) return sm.error();
    smoke.id = *sm;
    smoke.invViewProj = loc(smoke.id, "u_invViewProj");
    smoke.eye = loc(smoke.id, "u_eye");
    smoke.ortho = loc(smoke.id, "u_ortho");
    smoke.viewport = loc(smoke.id, "u_viewport");
    smoke.depth = loc(smoke.id, "u_depth");
    smoke.boxMin = loc(smoke.id, "u_boxMin");
    smoke.boxMax = loc(smoke.id, "u_boxMax");
    smoke.extinction = loc(smoke.id, "u_extinction");
    smoke.color = loc(smoke.id, "u_color");
    return {};
  }

  GLuint makeBuffer(const void* data, std::size_t bytes) {
    GLuint b = 0;
    gl.CreateBuffers(1, &b);
    gl.NamedBufferStorage(b, static_cast<GLsizeiptr>(std::max<std::size_t>(bytes, 1)), bytes ? data : nullptr, 0);
    return b;
  }

  void attrib(GLuint vao, GLuint index, GLint size, GLenum type, GLboolean normalized, GLuint offset) {
    gl.EnableVertexArrayAttrib(vao, index);
    gl.VertexArrayAttribFormat(vao, index, size, type, normalized, offset);
    gl.VertexArrayAttribBinding(vao, index, 0);
  }

  GpuLines makeLines(const std::vector<LineVertex>& verts) {
    GpuLines g;
    g.vertices = verts.size();
    g.vbo = makeBuffer(verts.data(), verts.size() * sizeof(LineVertex));
    gl.CreateVertexArrays(1, &g.vao);
    gl.VertexArrayVertexBuffer(g.vao, 0, g.vbo, 0, sizeof(LineVertex));
    attrib(g.vao, 0, 3, GL_FLOAT, GL_FALSE, offsetof(LineVertex, position));
    attrib(g.vao, 1, 4, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(LineVertex, color));
    return g;
  }

  void destroy(GpuMesh& m) {
    gl.DeleteVertexArrays(1, &m.vao);
    gl.DeleteBuffers(1, &m.vbo);
    gl.DeleteBuffers(1, &m.ibo);
    if (!m.textures.empty()) gl.DeleteTextures(static_cast<GLsizei>(m.textures.size()), m.textures.data());
  }
  void destroy(GpuCloud& c) {
    gl.DeleteVertexArrays(1, &c.vao);
    gl.DeleteBuffers(1, &c.vbo);
  }
  void destroy(GpuLines& l) {
    gl.DeleteVertexArrays(1, &l.vao);
    gl.DeleteBuffers(1, &l.vbo);
  }
  void destroyMsaa() {
    if (msaaFbo) gl.DeleteFramebuffers(1, &msaaFbo);
    if (msaaColor) gl.DeleteRenderbuffers(1, &msaaColor);
    if (msaaDepth) gl.DeleteRenderbuffers(1, &msaaDepth);
    msaaFbo = msaaColor = msaaDepth = 0;
    msaaWidth = msaaHeight = 0;
  }

  void destroyFxDepth() {
    if (fxDepthFbo) gl.DeleteFramebuffers(1, &fxDepthFbo);
    if (fxDepthTex) gl.DeleteTextures(1, &fxDepthTex);
    fxDepthFbo = fxDepthTex = 0;
    fxDepthWidth = fxDepthHeight = 0;
  }

  // Copies the current depth buffer into fxDepthTex (bound to unit 0 afterwards). A shader cannot
  // sample the depth buffer it is drawing into, and llvmpipe has no framebuffer fetch, so a copy it is.
  // Without MSAA the default framebuffer's depth (24 bits, with or without stencil) is copied with
  // glCopyTextureSubImage2D, which converts between depth formats; with MSAA sample 0 is blitted,
  // which needs the same format as msaaDepth (DEPTH_COMPONENT24).
  void copyDepth() {
    if (!fxDepthTex || fxDepthWidth != width || fxDepthHeight != height) {
      destroyFxDepth();
      gl.CreateTextures(GL_TEXTURE_2D, 1, &fxDepthTex);
      gl.TextureStorage2D(fxDepthTex, 1, GL_DEPTH_COMPONENT24, width, height);
      gl.TextureParameteri(fxDepthTex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl.TextureParameteri(fxDepthTex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      gl.TextureParameteri(fxDepthTex, GL_TEXTURE_COMPARE_MODE, GL_NONE);
      if (options.msaaSamples > 0) {
        gl.CreateFramebuffers(1, &fxDepthFbo);
        gl.NamedFramebufferTexture(fxDepthFbo, GL_DEPTH_ATTACHMENT, fxDepthTex, 0);
      }
      fxDepthWidth = width;
      fxDepthHeight = height;
    }
    if (options.msaaSamples > 0 && msaaFbo) {
      gl.BlitNamedFramebuffer(msaaFbo, fxDepthFbo, 0, 0, width, height, 0, 0, width, height, GL_DEPTH_BUFFER_BIT,
                              GL_NEAREST);
    } else {
      gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
      gl.CopyTextureSubImage2D(fxDepthTex, 0, 0, 0, 0, 0, width, height);
    }
    gl.BindTextureUnit(0, fxDepthTex);
  }

  void ensureMsaa() {
    if (options.msaaSamples <= 0) return;
    if (msaaFbo && msaaWidth == width && msaaHeight == height) return;
    destroyMsaa();
    gl.CreateFramebuffers(1, &msaaFbo);
    gl.CreateRenderbuffers(1, &msaaColor);
    gl.CreateRenderbuffers(1, &msaaDepth);
    gl.NamedRenderbufferStorageMultisample(msaaColor, options.msaaSamples, GL_RGBA8, width, height);
    gl.NamedRenderbufferStorageMultisample(msaaDepth, options.msaaSamples, GL_DEPTH_COMPONENT24, width, height);
    gl.NamedFramebufferRenderbuffer(msaaFbo, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaaColor);
    gl.NamedFramebufferRenderbuffer(msaaFbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaaDepth);
    msaaWidth = width;
    msaaHeight = height;
  }
};

Renderer::Renderer(Context& context) : m_context(context), m_impl(std::make_unique<Impl>()) {}

core::Result<std::unique_ptr<Renderer>> Renderer::create(Context& context, const RendererOptions& options) {
  context.makeCurrent();
  auto getString = reinterpret_cast<PFNGLGETSTRINGPROC>(context.getProcAddress("glGetString"));
  auto getIntegerv = reinterpret_cast<PFNGLGETINTEGERVPROC>(context.getProcAddress("glGetIntegerv"));
  if (!getString || !getIntegerv)
    return core::fail("render::Renderer::create(): the context provides no glGetString/glGetIntegerv");
  GLint major = 0, minor = 0;
  getIntegerv(GL_MAJOR_VERSION, &major);
  getIntegerv(GL_MINOR_VERSION, &minor);
  const auto* version = reinterpret_cast<const char*>(getString(GL_VERSION));
  const auto* rendererName = reinterpret_cast<const char*>(getString(GL_RENDERER));
  if (major * 10 + minor < 45)
    return core::fail("render::Renderer::create(): OpenGL 4.5 core is required, the context offers {}.{} "
                      "('{}' on '{}')", major, minor, version ? version : "?", rendererName ? rendererName : "?");
  if (options.msaaSamples < 0 || options.msaaSamples > 16)
    return core::fail("render::Renderer::create(): msaaSamples {} is outside 0..16", options.msaaSamples);

  std::unique_ptr<Renderer> r(new Renderer(context));
  Impl& d = *r->m_impl;
  d.options = options;
  if (auto st = d.gl.load(context); !st) return st.error();
  if (auto st = d.createPrograms(); !st) return st.error();

  // A unit 3-axis cross for drawMarker().
  const glm::u8vec4 white(255);
  d.gl.CreateVertexArrays(1, &d.emptyVao);
  d.marker = d.makeLines({{{-1, 0, 0}, white}, {{1, 0, 0}, white}, {{0, -1, 0}, white},
                          {{0, 1, 0}, white}, {{0, 0, -1}, white}, {{0, 0, 1}, white}});

  d.gl.Enable(GL_DEPTH_TEST);
  d.gl.DepthFunc(GL_LESS);
  d.gl.Enable(GL_PROGRAM_POINT_SIZE);
  d.gl.CullFace(GL_BACK);
  d.gl.FrontFace(GL_CCW);
  if (GLenum err = d.gl.GetError(); err != GL_NO_ERROR)
    return core::fail("render::Renderer::create(): GL error 0x{:x} while setting up", err);
  return r;
}

Renderer::~Renderer() {
  if (!m_impl || !m_impl->mesh.id) return;
  m_context.makeCurrent();
  Impl& d = *m_impl;
  for (auto& [id, m] : d.meshes) d.destroy(m);
  for (auto& [id, c] : d.clouds) d.destroy(c);
  for (auto& [id, l] : d.lineSets) d.destroy(l);
  d.destroy(d.marker);
  d.destroyMsaa();
  d.destroyFxDepth();
  d.gl.DeleteVertexArrays(1, &d.emptyVao);
  d.gl.DeleteProgram(d.flame.id);
  d.gl.DeleteProgram(d.smoke.id);
  if (d.depthFbo) d.gl.DeleteFramebuffers(1, &d.depthFbo);
  if (d.depthRb) d.gl.DeleteRenderbuffers(1, &d.depthRb);
  d.gl.DeleteProgram(d.mesh.id);
  d.gl.DeleteProgram(d.points.id);
  d.gl.DeleteProgram(d.lines.id);
}

// ---------------------------------------------------------------------------------------- resources

core::Result<MeshHandle> Renderer::upload(const core::Mesh& mesh) {
  if (auto st = mesh.validate(); !st)
    return core::fail("render::Renderer::upload(): mesh '{}': {}", mesh.name, st.message());
  for (const auto& mat : mesh.materials)
    if (mat.baseColorTexture >= static_cast<int>(mesh.textures.size()))
      return core::fail("render::Renderer::upload(): mesh '{}': material '{}' uses texture {} of {}", mesh.name,
                        mat.name, mat.baseColorTexture, mesh.textures.size());
  for (const auto& sub : mesh.submeshes)
    if (sub.material >= static_cast<int>(mesh.materials.size()) ||
        std::uint64_t(sub.firstIndex) + sub.indexCount > mesh.indices.size())
      return core::fail("render::Renderer::upload(): mesh '{}': a submesh is out of range", mesh.name);
  for (std::size_t i = 0; i < mesh.textures.size(); ++i) {
    const auto& img = mesh.textures[i].image;
    if (img.empty() || img.channels < 1 || img.channels > 4 ||
        img.data.size() != img.pixelCount() * static_cast<std::size_t>(img.channels))
      return core::fail("render::Renderer::upload(): mesh '{}': texture {} ('{}') is empty or not 1-4 channels "
                        "({}x{}x{})", mesh.name, i, mesh.textures[i].name, img.width, img.height, img.channels);
  }
  m_context.makeCurrent();
  Impl& d = *m_impl;
  auto& gl = d.gl;

  std::vector<glm::vec3> computedNormals;
  const std::vector<glm::vec3>* normals = &mesh.normals;
  if (mesh.normals.size() != mesh.positions.size()) {
    core::Mesh tmp;
    tmp.positions = mesh.positions;
    tmp.indices = mesh.indices;
    tmp.computeNormals();
    computedNormals = std::move(tmp.normals);
    normals = &computedNormals;
  }
  std::vector<MeshVertex> verts(mesh.positions.size());
  for (std::size_t i = 0; i < verts.size(); ++i) {
    verts[i].position = mesh.positions[i];
    verts[i].normal = i < normals->size() ? (*normals)[i] : glm::vec3(0, 0, 1);
    verts[i].uv = i < mesh.uvs.size() ? mesh.uvs[i] : glm::vec2(0.0f);
    verts[i].color = i < mesh.colors.size() ? mesh.colors[i] : glm::u8vec4(255);
  }

  GpuMesh g;
  g.vbo = d.makeBuffer(verts.data(), verts.size() * sizeof(MeshVertex));
  g.ibo = d.makeBuffer(mesh.indices.data(), mesh.indices.size() * sizeof(std::uint32_t));
  gl.CreateVertexArrays(1, &g.vao);
  gl.VertexArrayVertexBuffer(g.vao, 0, g.vbo, 0, sizeof(MeshVertex));
  gl.VertexArrayElementBuffer(g.vao, g.ibo);
  d.attrib(g.vao, 0, 3, GL_FLOAT, GL_FALSE, offsetof(MeshVertex, position));
  d.attrib(g.vao, 1, 3, GL_FLOAT, GL_FALSE, offsetof(MeshVertex, normal));
  d.attrib(g.vao, 2, 2, GL_FLOAT, GL_FALSE, offsetof(MeshVertex, uv));
  d.attrib(g.vao, 3, 4, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(MeshVertex, color));

  // Textures are sRGB-encoded images; an sRGB internal format makes the sampler return linear values.
  // Rows go up in the order given (top row first) so glTF UVs (v down) need no flip.
  for (const auto& tex : mesh.textures) {
    const auto& img = tex.image;
    std::vector<std::uint8_t> rgba(img.pixelCount() * 4);
    for (std::size_t p = 0; p < img.pixelCount(); ++p) {
      const std::uint8_t* s = &img.data[p * img.channels];
      std::uint8_t* o = &rgba[p * 4];
      switch (img.channels) {
        case 1: o[0] = o[1] = o[2] = s[0]; o[3] = 255; break;
        case 2: o[0] = o[1] = o[2] = s[0]; o[3] = s[1]; break;
        case 3: o[0] = s[0]; o[1] = s[1]; o[2] = s[2]; o[3] = 255; break;
        default: std::memcpy(o, s, 4); break;
      }
    }
    GLuint t = 0;
    gl.CreateTextures(GL_TEXTURE_2D, 1, &t);
    const int levels = 1 + static_cast<int>(std::floor(std::log2(std::max(img.width, img.height))));
    gl.TextureStorage2D(t, levels, GL_SRGB8_ALPHA8, img.width, img.height);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TextureSubImage2D(t, 0, 0, 0, img.width, img.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    gl.GenerateTextureMipmap(t);
    gl.TextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    gl.TextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TextureParameteri(t, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl.TextureParameteri(t, GL_TEXTURE_WRAP_T, GL_REPEAT);
    g.textures.push_back(t);
  }
  g.materials = mesh.materials;
  if (mesh.submeshes.empty()) {
    g.parts.push_back({0, static_cast<std::uint32_t>(mesh.indices.size()), mesh.materials.empty() ? -1 : 0});
  } else {
    for (const auto& s : mesh.submeshes) g.parts.push_back({s.firstIndex, s.indexCount, s.material});
  }
  g.triangles = mesh.triangleCount();
  const std::uint32_t id = d.nextId++;
  d.meshes.emplace(id, std::move(g));
  return MeshHandle{id};
}

core::Result<ModelHandle> Renderer::upload(const core::Model& model) {
  if (auto st = model.validate(); !st) return core::fail("render::Renderer::upload(): model: {}", st.message());
  GpuModel gm;
  for (const auto& mesh : model.meshes) {
    auto h = upload(mesh);
    if (!h) {
      for (MeshHandle m : gm.meshes) release(m);
      return h.error();
    }
    gm.meshes.push_back(*h);
  }
  const auto world = model.worldTransforms();
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const int m = model.nodes[i].mesh;
    if (m >= 0 && m < static_cast<int>(gm.meshes.size())) gm.instances.emplace_back(gm.meshes[m], world[i]);
  }
  const std::uint32_t id = m_impl->nextId++;
  m_impl->models.emplace(id, std::move(gm));
  return ModelHandle{id};
}

core::Result<CloudHandle> Renderer::upload(const core::PointCloud& cloud, const CloudUploadOptions& options) {
  if (auto st = cloud.validate(); !st) return core::fail("render::Renderer::upload(): point cloud: {}", st.message());
  m_context.makeCurrent();
  Impl& d = *m_impl;
  GpuCloud g;
  g.count = cloud.size();
  g.hasColors = cloud.hasColors();
  glm::vec3 lo(0.0f), hi(1.0f);
  if (!cloud.empty()) cloud.bounds(lo, hi);
  g.zRange = {lo.z, hi.z};

  std::vector<std::uint32_t> order;
  if (options.mortonSort && cloud.size() > 1) order = core::mortonOrder(cloud.positions);
  const auto src = [&](std::size_t i) { return order.empty() ? i : order[i]; };

  if (g.hasColors) {
    std::vector<PointVertex> verts(cloud.size());
    for (std::size_t i = 0; i < verts.size(); ++i) {
      const std::size_t s = src(i);
      verts[i] = {cloud.positions[s], glm::u8vec4(cloud.colors[s], 255)};
    }
    g.vbo = d.makeBuffer(verts.data(), verts.size() * sizeof(PointVertex));
  } else if (order.empty()) {
    g.vbo = d.makeBuffer(cloud.positions.data(), cloud.size() * sizeof(glm::vec3));
  } else {
    std::vector<glm::vec3> verts(cloud.size());
    for (std::size_t i = 0; i < verts.size(); ++i) verts[i] = cloud.positions[src(i)];
    g.vbo = d.makeBuffer(verts.data(), verts.size() * sizeof(glm::vec3));
  }
  d.gl.CreateVertexArrays(1, &g.vao);
  d.gl.VertexArrayVertexBuffer(g.vao, 0, g.vbo, 0, g.hasColors ? sizeof(PointVertex) : sizeof(glm::vec3));
  d.attrib(g.vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
  if (g.hasColors) d.attrib(g.vao, 1, 4, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(PointVertex, color));
  const std::uint32_t id = d.nextId++;
  d.clouds.emplace(id, g);
  return CloudHandle{id};
}

core::Result<LinesHandle> Renderer::uploadLines(const std::vector<glm::vec3>& segmentEndpoints,
                                                const std::vector<glm::u8vec4>& colors) {
  const std::size_t n = segmentEndpoints.size();
  if (n % 2 != 0)
    return core::fail("render::Renderer::uploadLines(): {} endpoints is not 2 per segment", n);
  if (!colors.empty() && colors.size() != n && colors.size() * 2 != n)
    return core::fail("render::Renderer::uploadLines(): {} colours for {} segments (need 0, {} or {})",
                      colors.size(), n / 2, n / 2, n);
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(segmentEndpoints[i].x) || !std::isfinite(segmentEndpoints[i].y) ||
        !std::isfinite(segmentEndpoints[i].z))
      return core::fail("render::Renderer::uploadLines(): endpoint {} is not finite", i);
  std::vector<LineVertex> verts(n);
  for (std::size_t i = 0; i < n; ++i) {
    glm::u8vec4 c(255);
    if (colors.size() == n) c = colors[i];
    else if (!colors.empty()) c = colors[i / 2];
    verts[i] = {segmentEndpoints[i], c};
  }
  m_context.makeCurrent();
  const std::uint32_t id = m_impl->nextId++;
  m_impl->lineSets.emplace(id, m_impl->makeLines(verts));
  return LinesHandle{id};
}

bool Renderer::valid(MeshHandle h) const { return m_impl->meshes.count(h.id) != 0; }
bool Renderer::valid(ModelHandle h) const { return m_impl->models.count(h.id) != 0; }
bool Renderer::valid(CloudHandle h) const { return m_impl->clouds.count(h.id) != 0; }
bool Renderer::valid(LinesHandle h) const { return m_impl->lineSets.count(h.id) != 0; }

void Renderer::release(MeshHandle h) {
  auto it = m_impl->meshes.find(h.id);
  if (it == m_impl->meshes.end()) return;
  m_context.makeCurrent();
  m_impl->destroy(it->second);
  m_impl->meshes.erase(it);
}

void Renderer::release(ModelHandle h) {
  auto it = m_impl->models.find(h.id);
  if (it == m_impl->models.end()) return;
  for (MeshHandle m : it->second.meshes) release(m);
  m_impl->models.erase(it);
}

void Renderer::release(CloudHandle h) {
  auto it = m_impl->clouds.find(h.id);
  if (it == m_impl->clouds.end()) return;
  m_context.makeCurrent();
  m_impl->destroy(it->second);
  m_impl->clouds.erase(it);
}

void Renderer::release(LinesHandle h) {
  auto it = m_impl->lineSets.find(h.id);
  if (it == m_impl->lineSets.end()) return;
  m_context.makeCurrent();
  m_impl->destroy(it->second);
  m_impl->lineSets.erase(it);
}

// ---------------------------------------------------------------------------------------- frames

void Renderer::beginFrame(const Camera& camera, const glm::vec4& clearColor) {
  const float aspect = static_cast<float>(std::max(1, m_context.width())) /
                       static_cast<float>(std::max(1, m_context.height()));
  m_impl->camera = camera;
  beginFrameImpl(camera.view(), camera.projection(aspect), camera.eye, clearColor);
}

void Renderer::beginFrame(const glm::mat4& view, const glm::mat4& projection, const glm::vec4& clearColor) {
  const glm::vec3 eye = glm::vec3(glm::inverse(glm::dmat4(view))[3]);
  Camera camera;  // kept only for its eye; the matrices below are what is drawn with
  camera.eye = eye;
  m_impl->camera = camera;
  beginFrameImpl(view, projection, eye, clearColor);
}

void Renderer::beginFrameImpl(const glm::mat4& view, const glm::mat4& projection, const glm::vec3& eye,
                              const glm::vec4& clearColor) {
  m_context.makeCurrent();
  Impl& d = *m_impl;
  auto& gl = d.gl;
  d.width = std::max(1, m_context.width());
  d.height = std::max(1, m_context.height());
  d.projection = projection;
  d.view = view;
  d.eye = eye;
  d.viewProj = projection * view;
  d.stats = {};
  d.ensureMsaa();
  gl.BindFramebuffer(GL_FRAMEBUFFER, d.options.msaaSamples > 0 ? d.msaaFbo : 0);
  gl.Viewport(0, 0, d.width, d.height);
  gl.DepthMask(GL_TRUE);
  gl.ClearColor(clearColor.r, clearColor.g, clearColor.b, clearColor.a);
  gl.ClearDepth(1.0);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  // Per-frame uniforms of the mesh program.
  gl.UseProgram(d.mesh.id);
  gl.UniformMatrix4fv(d.mesh.viewProj, 1, GL_FALSE, glm::value_ptr(d.viewProj));
  gl.Uniform3fv(d.mesh.eye, 1, glm::value_ptr(eye));
  gl.Uniform3fv(d.mesh.sky, 1, glm::value_ptr(d.options.skyColor));
  gl.Uniform3fv(d.mesh.ground, 1, glm::value_ptr(d.options.groundColor));
  gl.Uniform1f(d.mesh.headlight, d.options.headlight);
  gl.Uniform1i(d.mesh.texture, 0);
}

void Renderer::draw(MeshHandle h, const glm::mat4& model) {
  Impl& d = *m_impl;
  auto it = d.meshes.find(h.id);
  if (it == d.meshes.end()) return;
  const GpuMesh& g = it->second;
  auto& gl = d.gl;
  gl.UseProgram(d.mesh.id);
  gl.UniformMatrix4fv(d.mesh.model, 1, GL_FALSE, glm::value_ptr(model));
  const glm::mat3 normalMatrix = glm::inverseTranspose(glm::mat3(model));
  gl.UniformMatrix3fv(d.mesh.normalMatrix, 1, GL_FALSE, glm::value_ptr(normalMatrix));
  // A mirroring transform turns counter-clockwise front faces clockwise.
  gl.FrontFace(glm::determinant(glm::mat3(model)) < 0.0f ? GL_CW : GL_CCW);
  gl.BindVertexArray(g.vao);
  for (const auto& part : g.parts) {
    if (part.count == 0) continue;
    core::Material fallback;
    fallback.baseColor = glm::vec4(0.8f, 0.8f, 0.8f, 1.0f);
    const core::Material& mat = part.material >= 0 ? g.materials[part.material] : fallback;
    gl.Uniform4fv(d.mesh.baseColor, 1, glm::value_ptr(mat.baseColor));
    const bool textured = mat.baseColorTexture >= 0;
    gl.Uniform1i(d.mesh.hasTexture, textured ? 1 : 0);
    if (textured) gl.BindTextureUnit(0, g.textures[mat.baseColorTexture]);
    if (mat.doubleSided) gl.Disable(GL_CULL_FACE);
    else gl.Enable(GL_CULL_FACE);
    gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(part.count), GL_UNSIGNED_INT,
                    reinterpret_cast<const void*>(static_cast<std::uintptr_t>(part.first) * sizeof(std::uint32_t)));
    ++d.stats.drawCalls;
    d.stats.triangles += part.count / 3;
  }
  gl.FrontFace(GL_CCW);
}

void Renderer::draw(ModelHandle h, const glm::mat4& transform) {
  auto it = m_impl->models.find(h.id);
  if (it == m_impl->models.end()) return;
  for (const auto& [mesh, world] : it->second.instances) draw(mesh, transform * world);
}

void Renderer::draw(CloudHandle h, const glm::mat4& model, const PointStyle& style) {
  Impl& d = *m_impl;
  auto it = d.clouds.find(h.id);
  if (it == d.clouds.end() || it->second.count == 0) return;
  const GpuCloud& g = it->second;
  auto& gl = d.gl;
  gl.UseProgram(d.points.id);
  const glm::mat4 mvp = d.viewProj * model;
  gl.UniformMatrix4fv(d.points.mvp, 1, GL_FALSE, glm::value_ptr(mvp));
  int coloring = 0;
  if (style.coloring == PointColoring::Uniform) coloring = 1;
  else if (style.coloring == PointColoring::HeightRamp || !g.hasColors) coloring = 2;
  gl.Uniform1i(d.points.coloring, coloring);
  gl.Uniform4fv(d.points.color, 1, glm::value_ptr(style.color));
  gl.Uniform2f(d.points.zRange, g.zRange.x, g.zRange.y);
  gl.Uniform1i(d.points.attenuate, style.attenuate ? 1 : 0);
  gl.Uniform1f(d.points.sizePixels, std::max(style.sizePixels, 1.0f));
  gl.Uniform1f(d.points.worldSize, style.worldSize);
  gl.Uniform1f(d.points.pixelsPerUnit, d.projection[1][1] * 0.5f * static_cast<float>(d.height));
  gl.Uniform2f(d.points.sizeClamp, std::max(style.minPixels, 1.0f), std::max(style.maxPixels, style.minPixels));
  gl.BindVertexArray(g.vao);
  gl.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(g.count));
  ++d.stats.drawCalls;
  d.stats.points += g.count;
}

void Renderer::draw(LinesHandle h, const glm::mat4& model) {
  Impl& d = *m_impl;
  auto it = d.lineSets.find(h.id);
  if (it == d.lineSets.end() || it->second.vertices == 0) return;
  auto& gl = d.gl;
  gl.UseProgram(d.lines.id);
  const glm::mat4 mvp = d.viewProj * model;
  gl.UniformMatrix4fv(d.lines.mvp, 1, GL_FALSE, glm::value_ptr(mvp));
  gl.Uniform1i(d.lines.useColor, 0);
  gl.BindVertexArray(it->second.vao);
  gl.DrawArrays(GL_LINES, 0, static_cast<GLsizei>(it->second.vertices));
  ++d.stats.drawCalls;
  d.stats.lineSegments += it->second.vertices / 2;
}

void Renderer::drawMarker(const glm::vec3& position, float size, const glm::u8vec4& color) {
  Impl& d = *m_impl;
  auto& gl = d.gl;
  gl.UseProgram(d.lines.id);
  const glm::mat4 model = glm::scale(glm::translate(glm::mat4(1.0f), position), glm::vec3(size));
  const glm::mat4 mvp = d.viewProj * model;
  gl.UniformMatrix4fv(d.lines.mvp, 1, GL_FALSE, glm::value_ptr(mvp));
  gl.Uniform1i(d.lines.useColor, 1);
  const glm::vec4 c = glm::vec4(color) / 255.0f;
  gl.Uniform4fv(d.lines.color, 1, glm::value_ptr(c));
  gl.BindVertexArray(d.marker.vao);
  gl.DrawArrays(GL_LINES, 0, static_cast<GLsizei>(d.marker.vertices));
  ++d.stats.drawCalls;
  d.stats.lineSegments += 3;
}

// ---------------------------------------------------------------------------------------- effects

namespace {
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

void Renderer::drawFlame(const FlameStyle& style) {
  BSVR_ASSERT(finite(style.position) && std::isfinite(style.time), "Renderer::drawFlame(): position/time not finite");
  BSVR_ASSERT(std::isfinite(style.height) && style.height >= 0.0f, "Renderer::drawFlame(): height must be >= 0");
  BSVR_ASSERT(std::isfinite(style.radius) && style.radius >= 0.0f, "Renderer::drawFlame(): radius must be >= 0");
  BSVR_ASSERT(style.intensity >= 0.0f && style.intensity <= 1.0f, "Renderer::drawFlame(): intensity must be in 0..1");
  BSVR_ASSERT(style.particles >= 1 && style.particles <= 1024, "Renderer::drawFlame(): particles must be 1..1024");
  if (style.height <= 0.0f || style.radius <= 0.0f || style.intensity <= 0.0f) return;  // no fire (yet)
  Impl& d = *m_impl;
  auto& gl = d.gl;
  // The camera's right and up in world space: the first two columns of the inverse view.
  const glm::mat4 invView = glm::inverse(d.view);
  const glm::vec3 right = glm::normalize(glm::vec3(invView[0]));
  const glm::vec3 up = glm::normalize(glm::vec3(invView[1]));
  gl.UseProgram(d.flame.id);
  gl.UniformMatrix4fv(d.flame.viewProj, 1, GL_FALSE, glm::value_ptr(d.viewProj));
  gl.Uniform3fv(d.flame.camRight, 1, glm::value_ptr(right));
  gl.Uniform3fv(d.flame.camUp, 1, glm::value_ptr(up));
  gl.Uniform3fv(d.flame.base, 1, glm::value_ptr(style.position));
  gl.Uniform1f(d.flame.height, style.height);
  gl.Uniform1f(d.flame.radius, style.radius);
  gl.Uniform1f(d.flame.time, style.time);
  gl.Uniform1f(d.flame.intensity, style.intensity);
  gl.Uniform1ui(d.flame.seed, style.seed);
  // Mean particle rise speed (height / mean life in flame.vert), so the noise streams with them.
  gl.Uniform1f(d.flame.rise, style.height / (0.62f * std::sqrt(std::max(style.height, 0.05f))));
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl.DepthMask(GL_FALSE);
  gl.Disable(GL_CULL_FACE);
  gl.BindVertexArray(d.emptyVao);
  gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, style.particles);
  gl.DepthMask(GL_TRUE);
  gl.Disable(GL_BLEND);
  ++d.stats.drawCalls;
  d.stats.triangles += static_cast<std::size_t>(style.particles) * 2;
}

void Renderer::drawSmokeLayer(const SmokeLayerStyle& style) {
  BSVR_ASSERT(finite(style.boxMin) && finite(style.boxMax) && finite(style.color),
              "Renderer::drawSmokeLayer(): box/colour not finite");
  BSVR_ASSERT(std::isfinite(style.extinction) && style.extinction >= 0.0f,
              "Renderer::drawSmokeLayer(): extinction must be >= 0");
  if (!(style.boxMin.x < style.boxMax.x && style.boxMin.y < style.boxMax.y && style.boxMin.z < style.boxMax.z))
    return;  // an empty layer (e.g. the interface at the ceiling)
  Impl& d = *m_impl;
  auto& gl = d.gl;
  d.copyDepth();
  // Restore the frame's draw target (copyDepth may bind the read framebuffer only).
  gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, d.options.msaaSamples > 0 ? d.msaaFbo : 0);
  const glm::mat4 invViewProj = glm::mat4(glm::inverse(glm::dmat4(d.viewProj)));
  const bool ortho = d.projection[3][3] == 1.0f && d.projection[2][3] == 0.0f;
  gl.UseProgram(d.smoke.id);
  gl.UniformMatrix4fv(d.smoke.invViewProj, 1, GL_FALSE, glm::value_ptr(invViewProj));
  gl.Uniform3fv(d.smoke.eye, 1, glm::value_ptr(d.eye));
  gl.Uniform1i(d.smoke.ortho, ortho ? 1 : 0);
  gl.Uniform2f(d.smoke.viewport, static_cast<float>(d.width), static_cast<float>(d.height));
  gl.Uniform1i(d.smoke.depth, 0);
  gl.Uniform3fv(d.smoke.boxMin, 1, glm::value_ptr(style.boxMin));
  gl.Uniform3fv(d.smoke.boxMax, 1, glm::value_ptr(style.boxMax));
  gl.Uniform1f(d.smoke.extinction, style.extinction);
  gl.Uniform3fv(d.smoke.color, 1, glm::value_ptr(style.color));
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  gl.Disable(GL_DEPTH_TEST);
  gl.DepthMask(GL_FALSE);
  gl.Disable(GL_CULL_FACE);
  gl.BindVertexArray(d.emptyVao);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  gl.DepthMask(GL_TRUE);
  gl.Enable(GL_DEPTH_TEST);
  gl.Disable(GL_BLEND);
  ++d.stats.drawCalls;
  ++d.stats.triangles;
}

void Renderer::endFrame() {
  m_context.makeCurrent();
  Impl& d = *m_impl;
  d.gl.BindVertexArray(0);
  if (d.options.msaaSamples > 0 && d.msaaFbo) {
    d.gl.BlitNamedFramebuffer(d.msaaFbo, 0, 0, 0, d.width, d.height, 0, 0, d.width, d.height,
                              GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  d.gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Renderer::finish() {
  m_context.makeCurrent();
  m_impl->gl.Finish();
}

core::ImageU8 Renderer::readPixels() {
  m_context.makeCurrent();
  Impl& d = *m_impl;
  const int w = std::max(1, m_context.width());
  const int h = std::max(1, m_context.height());
  core::ImageU8 bottomUp(w, h, 3);
  d.gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  d.gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  d.gl.ReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, bottomUp.data.data());
  // GL's rows go up from the bottom; images go down from the top.
  core::ImageU8 img(w, h, 3);
  const std::size_t row = static_cast<std::size_t>(w) * 3;
  for (int y = 0; y < h; ++y)
    std::memcpy(&img.data[static_cast<std::size_t>(y) * row], &bottomUp.data[static_cast<std::size_t>(h - 1 - y) * row], row);
  return img;
}

core::ImageF Renderer::readDepth() {
  m_context.makeCurrent();
  Impl& d = *m_impl;
  auto& gl = d.gl;
  const int w = std::max(1, m_context.width());
  const int h = std::max(1, m_context.height());
  if (d.options.msaaSamples > 0 && d.msaaFbo) {
    // Depth cannot be resolved by averaging; copy sample 0 into a single-sample buffer of the same
    // format (the default framebuffer's depth format may differ, which a blit does not allow).
    if (!d.depthFbo || d.depthWidth != w || d.depthHeight != h) {
      if (d.depthFbo) gl.DeleteFramebuffers(1, &d.depthFbo);
      if (d.depthRb) gl.DeleteRenderbuffers(1, &d.depthRb);
      gl.CreateFramebuffers(1, &d.depthFbo);
      gl.CreateRenderbuffers(1, &d.depthRb);
      gl.NamedRenderbufferStorageMultisample(d.depthRb, 0, GL_DEPTH_COMPONENT24, w, h);
      gl.NamedFramebufferRenderbuffer(d.depthFbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, d.depthRb);
      d.depthWidth = w;
      d.depthHeight = h;
    }
    gl.BlitNamedFramebuffer(d.msaaFbo, d.depthFbo, 0, 0, w, h, 0, 0, w, h, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, d.depthFbo);
  } else {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  }
  std::vector<float> bottomUp(static_cast<std::size_t>(w) * h);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, bottomUp.data());
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  core::ImageF img(w, h, 1);
  // A 24-bit buffer holds k / (2^24 - 1); snap the float back to that grid before linearising so the
  // conversion to float costs nothing.
  constexpr double kSteps = 16777215.0;
  for (int y = 0; y < h; ++y) {
    const float* src = &bottomUp[static_cast<std::size_t>(h - 1 - y) * w];
    for (int x = 0; x < w; ++x) {
      const double wd = std::round(static_cast<double>(src[x]) * kSteps) / kSteps;
      img.at(x, y) = static_cast<float>(linearDepth(d.projection, wd));
    }
  }
  return img;
}

const FrameStats& Renderer::stats() const { return m_impl->stats; }

}  // namespace bsvr::render
