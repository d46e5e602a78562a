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

GlShader compile(const GlFunctions& gl, GLenum stage, const std::string& path,
                 const std::string& prelude) {
  std::string source = read_shader(path);
  // #version must stay the first line. "#line 2" after the prelude keeps the info log's
  // line numbers those of the file.
  const std::size_t eol = source.find('\n');
  source.insert(eol == std::string::npos ? source.size() : eol + 1, prelude + "#line 2\n");
  GlShader shader(gl.CreateShader(stage));
  if (!shader) throw std::runtime_error("GL: glCreateShader failed for " + path);
  const char* text = source.c_str();
  const auto length = static_cast<GLint>(source.size());
  gl.ShaderSource(shader.get(), 1, &text, &length);
  gl.CompileShader(shader.get());
  GLint ok = GL_FALSE, log_length = 0;
  gl.GetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    gl.GetShaderiv(shader.get(), GL_INFO_LOG_LENGTH, &log_length);
    std::string log(static_cast<std::size_t>(std::max(log_length, 1)), '\0');
    gl.GetShaderInfoLog(shader.get(), log_length, nullptr, log.data());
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
  const GlShader vertex = compile(gl, GL_VERTEX_SHADER, dir + vertex_file, prelude);
  const GlShader fragment = compile(gl, GL_FRAGMENT_SHADER, dir + fragment_file, prelude);
  GlProgramObject program(gl.CreateProgram());
  gl.AttachShader(program.get(), vertex.get());
  gl.AttachShader(program.get(), fragment.get());
  gl.LinkProgram(program.get());
  // The shaders go at the end of this scope: attached, they are only flagged for deletion, and
  // GL frees them with the program.
  GLint ok = GL_FALSE, log_length = 0;
  gl.GetProgramiv(program.get(), GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    gl.GetProgramiv(program.get(), GL_INFO_LOG_LENGTH, &log_length);
    std::string log(static_cast<std::size_t>(std::max(log_length, 1)), '\0');
    gl.GetProgramInfoLog(program.get(), log_length, nullptr, log.data());
    throw std::runtime_error("GL: linking " + dir + vertex_file + " + " + fragment_file +
                             " failed: " + one_line(log));
  }
  program_ = std::move(program);
}

}  // namespace floc
