#pragma once
// Owning handles for GL objects: buffers (vertex and pixel), vertex arrays, framebuffers,
// renderbuffers, textures, shaders, programs and fences. Each handle deletes its object when
// it goes, so no GL object is freed by hand. Private to floc_render, like gl_functions.h.

#include <utility>

#include "render/gl_functions.h"

namespace floc {

/// Owns one GL object, named by `Name` (a GLuint, or a GLsync for a fence), and deletes it with
/// `Delete` when destroyed, reset or assigned over. The empty name (0, null) means no object
/// and is never deleted. Move-only: exactly one handle deletes each object.
///
/// Threading: a handle is destroyed where its owner is, which must be the thread on which the
/// object's context is current, before the context goes (the Renderer's rule). The handle adds
/// no thread or order of its own.
template <typename Name, void (*Delete)(Name) noexcept>
class GlHandle {
 public:
  GlHandle() = default;
  /// Takes over `name` (as glGen*, glCreate* or glFenceSync returned it).
  explicit GlHandle(Name name) noexcept : name_(name) {}
  ~GlHandle() { reset(); }
  GlHandle(GlHandle&& other) noexcept : name_(std::exchange(other.name_, Name{})) {}
  GlHandle& operator=(GlHandle&& other) noexcept {
    if (this != &other) {
      reset();
      name_ = std::exchange(other.name_, Name{});
    }
    return *this;
  }
  GlHandle(const GlHandle&) = delete;
  GlHandle& operator=(const GlHandle&) = delete;

  /// The object's name, for binding and drawing (the handle keeps owning it); empty if none.
  Name get() const noexcept { return name_; }
  /// True if the handle owns an object.
  explicit operator bool() const noexcept { return name_ != Name{}; }
  /// Deletes the object now, if there is one; the handle is empty afterwards.
  void reset() noexcept {
    if (name_ != Name{}) Delete(std::exchange(name_, Name{}));
  }

 private:
  Name name_{};
};

// The delete functions. gl_functions() was loaded when the object was made, so it cannot
// throw here.
namespace gl_delete {
inline void buffer(GLuint name) noexcept {
  gl_functions().DeleteBuffers(1, &name);
}
inline void vertex_array(GLuint name) noexcept {
  gl_functions().DeleteVertexArrays(1, &name);
}
inline void framebuffer(GLuint name) noexcept {
  gl_functions().DeleteFramebuffers(1, &name);
}
inline void renderbuffer(GLuint name) noexcept {
  gl_functions().DeleteRenderbuffers(1, &name);
}
inline void texture(GLuint name) noexcept {
  gl_functions().DeleteTextures(1, &name);
}
inline void shader(GLuint name) noexcept {
  gl_functions().DeleteShader(name);
}
inline void program(GLuint name) noexcept {
  gl_functions().DeleteProgram(name);
}
inline void sync(GLsync fence) noexcept {
  gl_functions().DeleteSync(fence);
}
}  // namespace gl_delete

/// A buffer object: vertex data (GL_ARRAY_BUFFER) or a pixel buffer (GL_PIXEL_PACK_BUFFER).
using GlBuffer = GlHandle<GLuint, gl_delete::buffer>;
using GlVertexArray = GlHandle<GLuint, gl_delete::vertex_array>;
using GlFramebuffer = GlHandle<GLuint, gl_delete::framebuffer>;
using GlRenderbuffer = GlHandle<GLuint, gl_delete::renderbuffer>;
using GlTexture = GlHandle<GLuint, gl_delete::texture>;
using GlShader = GlHandle<GLuint, gl_delete::shader>;
/// A program object (GlProgram wraps one with its loading and uniforms).
using GlProgramObject = GlHandle<GLuint, gl_delete::program>;
/// A fence from glFenceSync.
using GlFence = GlHandle<GLsync, gl_delete::sync>;

/// One new object from a glGen* entry point, owned:
/// `GlBuffer buffer = gl_generate<GlBuffer>(gl.GenBuffers);`
template <typename Handle, typename Generate>
Handle gl_generate(Generate generate) {
  GLuint name = 0;
  generate(1, &name);
  return Handle(name);
}

}  // namespace floc
