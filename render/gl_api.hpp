#pragma once
/// @file gl_api.hpp
/// The OpenGL 4.5 core functions the renderer uses, loaded at run time from
/// the active backend's GetProcAddress (OSMesa or EGL). Going through one
/// table keeps the two backends' libraries from competing for the gl* symbols.
/// Call render::Gl() only while a GlContext is current.

#include <GL/glcorearb.h>

#include <functional>

// GL/gl.h (pulled in by osmesa.h) defines GL_VERSION_1_1, which makes
// glcorearb.h skip the pointer types of the OpenGL 1.1 functions; declare
// them here (an identical typedef may be repeated in C++).
typedef void(APIENTRYP PFNGLPOLYGONOFFSETPROC)(GLfloat factor, GLfloat units);
typedef void(APIENTRYP PFNGLDRAWARRAYSPROC)(GLenum mode, GLint first, GLsizei count);
typedef void(APIENTRYP PFNGLDRAWELEMENTSPROC)(GLenum mode, GLsizei count, GLenum type, const void* indices);
typedef void(APIENTRYP PFNGLGENTEXTURESPROC)(GLsizei n, GLuint* textures);
typedef void(APIENTRYP PFNGLBINDTEXTUREPROC)(GLenum target, GLuint texture);
typedef void(APIENTRYP PFNGLDELETETEXTURESPROC)(GLsizei n, const GLuint* textures);

namespace uavform::render {

#define UAVFORM_GL_FUNCTIONS(X)                                                                 \
  X(PFNGLGETERRORPROC, GetError)                                                                \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                                          \
  X(PFNGLGETSTRINGPROC, GetString)                                                              \
  X(PFNGLVIEWPORTPROC, Viewport)                                                                \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                                            \
  X(PFNGLCLEARPROC, Clear)                                                                      \
  X(PFNGLENABLEPROC, Enable)                                                                    \
  X(PFNGLDISABLEPROC, Disable)                                                                  \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                                              \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                              \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                                              \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                                      \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                                            \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                                          \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                                            \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                                                        \
  X(PFNGLFINISHPROC, Finish)                                                                    \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                                  \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                                  \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                                  \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                                    \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                                            \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                                \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                                \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)                    \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                                          \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                                  \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                                            \
  X(PFNGLCREATESHADERPROC, CreateShader)                                                        \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                                        \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                                      \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                                          \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                                \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                                      \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                                        \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                                          \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                                        \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                              \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                                        \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                                      \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                                            \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                                            \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                                              \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                                              \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                                              \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                                            \
  X(PFNGLUNIFORM4FVPROC, Uniform4fv)                                                            \
  X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                                                \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                                \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                                  \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                                  \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                                            \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                                            \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                                            \
  X(PFNGLBUFFERDATAPROC, BufferData)                                                            \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                                      \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                          \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                                  \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                                          \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                                          \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                                            \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                                      \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                                    \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)

struct GlApi {
#define UAVFORM_GL_MEMBER(type, name) type name = nullptr;
  UAVFORM_GL_FUNCTIONS(UAVFORM_GL_MEMBER)
#undef UAVFORM_GL_MEMBER
};

/// The backend's GetProcAddress (OSMesaGetProcAddress, eglGetProcAddress).
using GlProcLoader = std::function<void*(const char* name)>;

/// Loads every function; throws std::runtime_error naming the first missing one.
GlApi LoadGlApi(const GlProcLoader& loader, const char* backend);

/// The table of this thread's current context (set by GlContext).
const GlApi& Gl();
void SetCurrentGlApi(const GlApi* api);

}  // namespace uavform::render
