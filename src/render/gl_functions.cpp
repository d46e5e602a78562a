#include "render/gl_functions.h"

#include <EGL/egl.h>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace floc {
namespace {

GlFunctions load_gl_functions() {
  GlFunctions gl;
  // EGL spells GL entry points with their "gl" prefix; the X-macro names drop it.
#define FLOC_GL_LOAD(type, name)                                                       \
  gl.name = reinterpret_cast<type>(eglGetProcAddress("gl" #name));                     \
  if (gl.name == nullptr) {                                                            \
    throw std::runtime_error("GL: eglGetProcAddress(\"gl" #name                        \
                             "\") returned null; the EGL/GL driver lacks OpenGL 3.3 "  \
                             "core (install libegl-mesa0 libgl1-mesa-dri on Debian)"); \
  }
  FLOC_GL_FUNCTIONS(FLOC_GL_LOAD)
#undef FLOC_GL_LOAD
  return gl;
}

const char* gl_error_name(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "unknown GL error";
  }
}

}  // namespace

const GlFunctions& gl_functions() {
  static const GlFunctions gl = load_gl_functions();
  return gl;
}

void check_gl(const GlFunctions& gl, const char* what) {
  const GLenum error = gl.GetError();
  if (error == GL_NO_ERROR) return;
  // Later errors are usually consequences of the first: report that one, drop the rest
  // (bounded, since a lost context may keep returning errors).
  for (int i = 0; i < 16 && gl.GetError() != GL_NO_ERROR; ++i) {
  }
  char code[16];
  std::snprintf(code, sizeof code, "0x%04X", error);
  throw std::runtime_error(std::string("GL: ") + what + " failed: " + code + " " +
                           gl_error_name(error));
}

}  // namespace floc
