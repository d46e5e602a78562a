#include "render/gl_program.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "render/data_dir.h"

namespace floc {
namespace {

std::string read_shader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("GL: shader file " + path +
                             " not found (set FLOC_SHADER_DIR to floc's shaders/ folder)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The info log on one line: GLSL compilers write one message per line.
std::string one_line(std::string log) {
  while (!log.empty() && (log.back() == '\n' || log.back() == ' ' || log.back() == '\0')) {
    log.pop_back();
  }
  for (std::size_t i = 0; (i = log.find('\n', i)) != std::string::npos;) log.replace(i, 1, " | ");
  return log.empty() ? "(no info log)" : log;
}

GLuint compile(const GlFunctions& gl, GLenum stage, const std::string& path,
               const std::string& prelude) {
  std::string source = read_shader(path);
  // #version must stay the first line. "#line 2" after the prelude keeps the info log's
  // line numbers those of the file.
  const std::size_t eol = source.find('\n');
  source.insert(eol == std::string::npos ? source.size() : eol + 1, prelude + "#line 2\n");
  const GLuint shader = gl.CreateShader(stage);
  if (shader == 0) throw std::runtime_error("GL: glCreateShader failed for " + path);
  const char* text = source.c_str();
  const auto length = static_cast<GLint>(source.size());
  gl.ShaderSource(shader, 1, &text, &length);
  gl.CompileShader(shader);
  GLint ok = GL_FALSE, log_length = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    gl.GetShaderiv(shader, GL_INFO_LOG_LENGTH, &log_length);
    std::string log(static_cast<std::size_t>(std::max(log_length, 1)), '\0');
    gl.GetShaderInfoLog(shader, log_length, nullptr, log.data());
    gl.DeleteShader(shader);
    throw std::runtime_error("GL: compiling " + path + " failed: " + one_line(log));
  }
  return shader;
}

}  // namespace

std::string shader_directory() {
  return data_directory("shaders", "FLOC_SHADER_DIR", FLOC_SHADER_DIR);
}

GlProgram::GlProgram(const GlFunctions& gl, const std::string& vertex_file,
                     const std::string& fragment_file, const std::string& defines)
    : gl_(&gl) {
  const std::string dir = shader_directory() + "/";
  const std::string prelude = defines + read_shader(dir + "common.glsl") + "\n";
  const GLuint vertex = compile(gl, GL_VERTEX_SHADER, dir + vertex_file, prelude);
  GLuint fragment = 0;
  try {
    fragment = compile(gl, GL_FRAGMENT_SHADER, dir + fragment_file, prelude);
  } catch (...) {
    gl.DeleteShader(vertex);
    throw;
  }
  id_ = gl.CreateProgram();
  gl.AttachShader(id_, vertex);
  gl.AttachShader(id_, fragment);
  gl.LinkProgram(id_);
  // Attached shaders are only flagged here; GL frees them with the program.
  gl.DeleteShader(vertex);
  gl.DeleteShader(fragment);
  GLint ok = GL_FALSE, log_length = 0;
  gl.GetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    gl.GetProgramiv(id_, GL_INFO_LOG_LENGTH, &log_length);
    std::string log(static_cast<std::size_t>(std::max(log_length, 1)), '\0');
    gl.GetProgramInfoLog(id_, log_length, nullptr, log.data());
    gl.DeleteProgram(id_);
    id_ = 0;
    throw std::runtime_error("GL: linking " + dir + vertex_file + " + " + fragment_file +
                             " failed: " + one_line(log));
  }
}

GlProgram::~GlProgram() {
  if (id_ != 0) gl_->DeleteProgram(id_);
}

GlProgram::GlProgram(GlProgram&& other) noexcept
    : gl_(other.gl_), id_(std::exchange(other.id_, 0)) {}

GlProgram& GlProgram::operator=(GlProgram&& other) noexcept {
  if (this != &other) {
    if (id_ != 0) gl_->DeleteProgram(id_);
    gl_ = other.gl_;
    id_ = std::exchange(other.id_, 0);
  }
  return *this;
}

}  // namespace floc
