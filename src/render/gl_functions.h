#pragma once
// OpenGL 3.3 core entry points, loaded at run time through eglGetProcAddress.
//
// Why not link libGL/libOpenGL and call the prototypes directly: that works under glvnd
// (Debian's libOpenGL dispatches to whatever EGL made current), but not with older vendor
// libGLs that only dispatch to GLX contexts. EGL 1.5 (and EGL_KHR_get_all_proc_addresses)
// returns every core GL function, and the EGL spec makes those pointers independent of the
// display and context, so one process-wide table serves every EglContext. Private to
// floc_render: public headers do not include GL.

#include <GL/glcorearb.h>

namespace floc {

// Every GL function floc_render calls (the glIs* ones for its tests: gl_handle_test.cpp asks
// whether a handle deleted its object): X(pointer type, name without the "gl" prefix).
#define FLOC_GL_FUNCTIONS(X)                                                 \
  X(PFNGLGETSTRINGPROC, GetString)                                           \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                       \
  X(PFNGLGETFLOATVPROC, GetFloatv)                                       \
  X(PFNGLGETERRORPROC, GetError)                                             \
  X(PFNGLENABLEPROC, Enable)                                                 \
  X(PFNGLDISABLEPROC, Disable)                                               \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                           \
  X(PFNGLBLENDEQUATIONPROC, BlendEquation)                                   \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                           \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                           \
  X(PFNGLVIEWPORTPROC, Viewport)                                             \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                         \
  X(PFNGLCLEARDEPTHPROC, ClearDepth)                                         \
  X(PFNGLCLEARPROC, Clear)                                                   \
  X(PFNGLFLUSHPROC, Flush)                                                   \
  X(PFNGLFINISHPROC, Finish)                                                 \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                       \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                         \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                               \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                         \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                               \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)               \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                 \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                               \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                             \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                       \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                             \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                       \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample) \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                         \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                   \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                         \
  X(PFNGLBUFFERDATAPROC, BufferData)                                         \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                   \
  X(PFNGLMAPBUFFERRANGEPROC, MapBufferRange)                                 \
  X(PFNGLUNMAPBUFFERPROC, UnmapBuffer)                                       \
  X(PFNGLFENCESYNCPROC, FenceSync)                                           \
  X(PFNGLCLIENTWAITSYNCPROC, ClientWaitSync)                                 \
  X(PFNGLDELETESYNCPROC, DeleteSync)                                         \
  X(PFNGLCREATESHADERPROC, CreateShader)                                     \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                     \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                   \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                       \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                             \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                     \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                   \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                     \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                       \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                     \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                           \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                   \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                         \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                         \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                           \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                           \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                           \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                                           \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                                           \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                             \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                               \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                         \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                               \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)               \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                       \
  X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                       \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                         \
  X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced)                       \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                       \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                 \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                       \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                   \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                         \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                   \
  X(PFNGLISBUFFERPROC, IsBuffer)                                             \
  X(PFNGLISVERTEXARRAYPROC, IsVertexArray)                                   \
  X(PFNGLISFRAMEBUFFERPROC, IsFramebuffer)                                   \
  X(PFNGLISRENDERBUFFERPROC, IsRenderbuffer)                                 \
  X(PFNGLISTEXTUREPROC, IsTexture)                                           \
  X(PFNGLISSHADERPROC, IsShader)                                             \
  X(PFNGLISPROGRAMPROC, IsProgram)                                           \
  X(PFNGLISSYNCPROC, IsSync)

/// The GL entry points floc_render uses, as function pointers (`gl.Clear(...)`).
struct GlFunctions {
#define FLOC_GL_DECLARE(type, name) type name = nullptr;
  FLOC_GL_FUNCTIONS(FLOC_GL_DECLARE)
#undef FLOC_GL_DECLARE
};

/// The process-wide table, loaded on first use (thread-safe). Throws std::runtime_error
/// naming the first entry point EGL does not provide.
const GlFunctions& gl_functions();

/// Throws std::runtime_error "GL: <what> failed: 0x0502 GL_INVALID_OPERATION" if the GL
/// error flag is set; clears it. For checks at resource creation, not in the draw loop.
void check_gl(const GlFunctions& gl, const char* what);

}  // namespace floc
