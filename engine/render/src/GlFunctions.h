// engine/render (private): the table of every GL function the renderer calls, filled from the
// context's getProcAddress. Calling gl* symbols directly would bind to whichever of libOSMesa / libGL
// the dynamic linker saw first, which is wrong for one of the two kinds of context.
#pragma once
#include <GL/glcorearb.h>

#include "bsvr/core/Result.h"
#include "bsvr/render/Context.h"

// X(PFN type, name without the "gl" prefix)
#define BSVR_GL_FUNCTIONS(X)                                                   \
  X(PFNGLGETSTRINGPROC, GetString)                                             \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                         \
  X(PFNGLGETERRORPROC, GetError)                                               \
  X(PFNGLENABLEPROC, Enable)                                                   \
  X(PFNGLDISABLEPROC, Disable)                                                 \
  X(PFNGLVIEWPORTPROC, Viewport)                                               \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                           \
  X(PFNGLCLEARDEPTHPROC, ClearDepth)                                           \
  X(PFNGLCLEARPROC, Clear)                                                     \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                             \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                             \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                             \
  X(PFNGLCULLFACEPROC, CullFace)                                               \
  X(PFNGLFRONTFACEPROC, FrontFace)                                             \
  X(PFNGLFINISHPROC, Finish)                                                   \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                         \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                           \
  X(PFNGLCREATESHADERPROC, CreateShader)                                       \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                       \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                     \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                         \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                               \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                       \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                     \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                       \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                         \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                       \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                             \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                     \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                           \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                           \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                             \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                             \
  X(PFNGLUNIFORM1UIPROC, Uniform1ui)                                           \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                             \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                           \
  X(PFNGLUNIFORM4FVPROC, Uniform4fv)                                           \
  X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                               \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                               \
  X(PFNGLCREATEBUFFERSPROC, CreateBuffers)                                     \
  X(PFNGLNAMEDBUFFERSTORAGEPROC, NamedBufferStorage)                           \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                     \
  X(PFNGLCREATEVERTEXARRAYSPROC, CreateVertexArrays)                           \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                           \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                 \
  X(PFNGLVERTEXARRAYVERTEXBUFFERPROC, VertexArrayVertexBuffer)                 \
  X(PFNGLVERTEXARRAYELEMENTBUFFERPROC, VertexArrayElementBuffer)               \
  X(PFNGLENABLEVERTEXARRAYATTRIBPROC, EnableVertexArrayAttrib)                 \
  X(PFNGLVERTEXARRAYATTRIBFORMATPROC, VertexArrayAttribFormat)                 \
  X(PFNGLVERTEXARRAYATTRIBBINDINGPROC, VertexArrayAttribBinding)               \
  X(PFNGLCREATETEXTURESPROC, CreateTextures)                                   \
  X(PFNGLTEXTURESTORAGE2DPROC, TextureStorage2D)                               \
  X(PFNGLTEXTURESUBIMAGE2DPROC, TextureSubImage2D)                             \
  X(PFNGLGENERATETEXTUREMIPMAPPROC, GenerateTextureMipmap)                     \
  X(PFNGLTEXTUREPARAMETERIPROC, TextureParameteri)                             \
  X(PFNGLBINDTEXTUREUNITPROC, BindTextureUnit)                                 \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                   \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                           \
  X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced)                         \
  X(PFNGLCOPYTEXTURESUBIMAGE2DPROC, CopyTextureSubImage2D)                     \
  X(PFNGLNAMEDFRAMEBUFFERTEXTUREPROC, NamedFramebufferTexture)                 \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                                       \
  X(PFNGLCREATEFRAMEBUFFERSPROC, CreateFramebuffers)                           \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                           \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                 \
  X(PFNGLNAMEDFRAMEBUFFERRENDERBUFFERPROC, NamedFramebufferRenderbuffer)       \
  X(PFNGLCHECKNAMEDFRAMEBUFFERSTATUSPROC, CheckNamedFramebufferStatus)         \
  X(PFNGLBLITNAMEDFRAMEBUFFERPROC, BlitNamedFramebuffer)                       \
  X(PFNGLCREATERENDERBUFFERSPROC, CreateRenderbuffers)                         \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                         \
  X(PFNGLNAMEDRENDERBUFFERSTORAGEMULTISAMPLEPROC, NamedRenderbufferStorageMultisample)

namespace bsvr::render {

struct GlFunctions {
#define BSVR_GL_DECLARE(type, name) type name = nullptr;
  BSVR_GL_FUNCTIONS(BSVR_GL_DECLARE)
#undef BSVR_GL_DECLARE

  // Fills every entry; fails naming the first function the context does not provide.
  core::Status load(const Context& context);
};

}  // namespace bsvr::render
