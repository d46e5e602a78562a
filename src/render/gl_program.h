#pragma once
// GLSL programs loaded from shaders/ at run time (one file per stage).

#include <string>

#include "render/gl_functions.h"
#include "render/gl_handle.h"

namespace floc {

/// The folder shaders are read from: $FLOC_SHADER_DIR if set, else an installed floc's
/// share/floc/shaders, else the source tree's shaders/ (see data_dir.h).
std::string shader_directory();

/// A linked vertex + fragment program. Move-only; deletes the program with it (the GL
/// context must still be current then).
class GlProgram {
 public:
  GlProgram() = default;
  /// Reads `<shader_directory()>/<vertex_file>` and `.../<fragment_file>`, compiles and links.
  /// After each file's #version line go `defines` (e.g. "#define HEAD_DISC\n", to build
  /// variants of one file) and shaders/common.glsl (functions every stage shares). Throws
  /// std::runtime_error with one line naming a missing file, or the file and the GL info log of a
  /// failed compile or link.
  GlProgram(const GlFunctions& gl, const std::string& vertex_file, const std::string& fragment_file,
            const std::string& defines = "");

  /// The GL program name (0 when empty).
  GLuint id() const { return program_.get(); }
  /// Location of uniform `name`, -1 if the program has none by that name (GL ignores -1).
  GLint uniform(const char* name) const { return gl_->GetUniformLocation(program_.get(), name); }

 private:
  const GlFunctions* gl_ = nullptr;
  GlProgramObject program_;
};

}  // namespace floc
