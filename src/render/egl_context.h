#pragma once
// A headless OpenGL 3.3+ core context through EGL: no window, no display server, no surface.

#include <memory>
#include <string>

namespace floc {

/// Owns an EGL display and an OpenGL (3.3 or newer, core profile) context, current on the
/// thread that created it with no surface (EGL_KHR_surfaceless_context); the renderer draws
/// into its own framebuffer objects.
///
/// Which display is tried, by `device` (or, when that is empty, the environment variable
/// FLOC_EGL_DEVICE; both empty means "auto"):
///   "auto"        hardware EGL devices (EGL_EXT_platform_device) in order, then the software
///                 device (Mesa's llvmpipe), then Mesa's surfaceless platform, then
///                 EGL_DEFAULT_DISPLAY; the first that gives a GL 3.3 core context wins.
///   "software"    the software device, then surfaceless (both llvmpipe on Mesa).
///   "surfaceless" only EGL_PLATFORM_SURFACELESS_MESA.   "default" only EGL_DEFAULT_DISPLAY.
///   "<n>"         only EGL device n (0-based, as eglQueryDevicesEXT lists them).
///   "none"        nothing: fails with the no-display error (to test that path).
/// Failure throws std::runtime_error with one line naming what was tried, the failing EGL
/// call and its error code, and the packages to install.
///
/// Threading: an EGL context is current on one thread at a time. The constructor makes it
/// current on the calling thread; the simplest pipeline creates the context (and the
/// Renderer) on the render thread itself and destroys them there. To move it, call
/// release_current() on the old thread, then make_current() on the new one.
/// "" when `device` is a choice the constructor knows (any case, blanks around it; "" is
/// the default), else one line saying what was given and what is allowed. No EGL call: for
/// checking a command line before anything starts.
std::string egl_device_problem(const std::string& device);

class EglContext {
 public:
  /// Creates the context and makes it current on this thread (see the class comment).
  explicit EglContext(const std::string& device = "");
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// GL_VENDOR of the context actually created, e.g. "Mesa" or "NVIDIA Corporation".
  const std::string& vendor() const { return vendor_; }
  /// GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"; record it in run.json.
  const std::string& renderer() const { return renderer_; }
  /// GL_VERSION, e.g. "4.5 (Core Profile) Mesa 22.3.6".
  const std::string& gl_version() const { return gl_version_; }
  /// Which EGL display was taken: "device 0", "device 1 (software)", "surfaceless", "default".
  const std::string& platform() const { return platform_; }
  /// The EGL version of that display, e.g. "1.5".
  const std::string& egl_version() const { return egl_version_; }
  /// GL major and minor version (GL_MAJOR_VERSION, GL_MINOR_VERSION).
  int gl_major() const { return gl_major_; }
  int gl_minor() const { return gl_minor_; }
  /// True if GL_CONTEXT_PROFILE_MASK reports the core profile.
  bool core_profile() const { return core_profile_; }
  /// True for a software rasteriser (Mesa's llvmpipe, softpipe or swrast). There MSAA costs
  /// several times the frame time and adds little (the renderer anti-aliases every primitive
  /// in its shaders), so callers should ask for RenderSettings::samples = 1.
  bool software() const { return software_; }

  /// Makes the context current on the calling thread (it must not be current elsewhere).
  void make_current();
  /// Releases the context from the calling thread, so another thread can make it current.
  void release_current();

 private:
  struct Egl;  // the EGL display and context, held by handles (egl_context.cpp)
  std::unique_ptr<Egl> egl_;
  std::string vendor_, renderer_, gl_version_, platform_, egl_version_;
  int gl_major_ = 0, gl_minor_ = 0;
  bool core_profile_ = false;
  bool software_ = false;
};

}  // namespace floc
