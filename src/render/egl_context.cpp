#include "render/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "render/gl_functions.h"

namespace floc {
namespace {

constexpr const char* kInstallHint =
    "install libegl1 libegl-mesa0 libgl1-mesa-dri (Debian) or set FLOC_EGL_DEVICE "
    "(auto, software, surfaceless, default or a device index)";

const char* egl_error_name(EGLint error) {
  switch (error) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default:
      return "unknown EGL error";
  }
}

/// "eglInitialize failed: 0x3001 EGL_NOT_INITIALIZED", with the error EGL holds now.
std::string egl_failure(const char* call) {
  const EGLint error = eglGetError();
  char code[16];
  std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(error));
  return std::string(call) + " failed: " + code + " " + egl_error_name(error);
}

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::string all = std::string(" ") + list + " ";
  return all.find(std::string(" ") + name + " ") != std::string::npos;
}

// eglInitialize/eglTerminate act on a display shared by the whole process (the same
// device gives the same EGLDisplay), so two EglContexts on one display must not terminate
// it under each other: count the users and terminate with the last.
std::mutex display_mutex;
std::map<EGLDisplay, int> display_users;

bool acquire_display(EGLDisplay display, EGLint* major, EGLint* minor) {
  std::lock_guard lock(display_mutex);
  if (eglInitialize(display, major, minor) != EGL_TRUE) return false;
  ++display_users[display];
  return true;
}

void release_display(EGLDisplay display) {
  std::lock_guard lock(display_mutex);
  auto it = display_users.find(display);
  if (it == display_users.end()) return;
  if (--it->second == 0) {
    display_users.erase(it);
    eglTerminate(display);
  }
}

/// One use of an initialised display (acquire_display), released when this goes: the last use
/// terminates the display. Move-only.
class DisplayUse {
 public:
  DisplayUse() = default;
  explicit DisplayUse(EGLDisplay display) : display_(display) {}
  ~DisplayUse() { reset(); }
  DisplayUse(DisplayUse&& other) noexcept
      : display_(std::exchange(other.display_, EGL_NO_DISPLAY)) {}
  DisplayUse& operator=(DisplayUse&& other) noexcept {
    if (this != &other) {
      reset();
      display_ = std::exchange(other.display_, EGL_NO_DISPLAY);
    }
    return *this;
  }
  DisplayUse(const DisplayUse&) = delete;
  DisplayUse& operator=(const DisplayUse&) = delete;

  EGLDisplay get() const { return display_; }
  void reset() {
    if (display_ != EGL_NO_DISPLAY) release_display(std::exchange(display_, EGL_NO_DISPLAY));
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
};

/// An OpenGL context of an EGL display, destroyed when this goes, after releasing it if it is
/// current on this thread. Declare it after the DisplayUse of its display, so that it goes
/// first. Move-only.
class ContextHandle {
 public:
  ContextHandle() = default;
  ContextHandle(EGLDisplay display, EGLContext context) : display_(display), context_(context) {}
  ~ContextHandle() { reset(); }
  ContextHandle(ContextHandle&& other) noexcept
      : display_(other.display_), context_(std::exchange(other.context_, EGL_NO_CONTEXT)) {}
  ContextHandle& operator=(ContextHandle&& other) noexcept {
    if (this != &other) {
      reset();
      display_ = other.display_;
      context_ = std::exchange(other.context_, EGL_NO_CONTEXT);
    }
    return *this;
  }
  ContextHandle(const ContextHandle&) = delete;
  ContextHandle& operator=(const ContextHandle&) = delete;

  EGLContext get() const { return context_; }
  explicit operator bool() const { return context_ != EGL_NO_CONTEXT; }
  void reset() {
    if (context_ == EGL_NO_CONTEXT) return;
    eglBindAPI(EGL_OPENGL_API);  // the current context is per thread and per client API
    if (eglGetCurrentContext() == context_) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    eglDestroyContext(display_, std::exchange(context_, EGL_NO_CONTEXT));
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

enum class Kind { kDevice, kSurfaceless, kDefault };

/// One display to try.
struct Candidate {
  Kind kind;
  EGLDeviceEXT device = EGL_NO_DEVICE_EXT;
  std::string name;  // "device 0", "device 1 (software)", "surfaceless", "default"
};

/// The EGL devices, with names; `software` says which are Mesa's software rasteriser.
struct DeviceList {
  std::vector<EGLDeviceEXT> devices;
  std::vector<bool> software;
  std::vector<std::string> names;
  std::string problem;  // why the list is empty, if it is
};

DeviceList enumerate_devices(const char* client_extensions) {
  DeviceList list;
  if (!has_extension(client_extensions, "EGL_EXT_platform_base")) {
    // glvnd's libEGL offers the platform extensions only when a vendor library loaded.
    list.problem = "libEGL loaded no vendor driver (is libegl-mesa0 installed?)";
    return list;
  }
  if (!has_extension(client_extensions, "EGL_EXT_device_enumeration") ||
      !has_extension(client_extensions, "EGL_EXT_platform_device")) {
    list.problem = "EGL_EXT_device_enumeration/EGL_EXT_platform_device missing";
    return list;
  }
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (query_devices == nullptr || query_string == nullptr) {
    list.problem = "eglQueryDevicesEXT missing";
    return list;
  }
  EGLint count = 0;
  if (query_devices(0, nullptr, &count) != EGL_TRUE) {
    list.problem = egl_failure("eglQueryDevicesEXT");
    return list;
  }
  list.devices.resize(static_cast<std::size_t>(count));
  if (count > 0 && query_devices(count, list.devices.data(), &count) != EGL_TRUE) {
    list.problem = egl_failure("eglQueryDevicesEXT");
    list.devices.clear();
    return list;
  }
  list.devices.resize(static_cast<std::size_t>(count));
  if (count == 0) list.problem = "eglQueryDevicesEXT found no device";
  for (std::size_t i = 0; i < list.devices.size(); ++i) {
    const char* extensions = query_string(list.devices[i], EGL_EXTENSIONS);
    const bool software = has_extension(extensions, "EGL_MESA_device_software");
    std::string name = "device " + std::to_string(i);
    if (software) {
      name += " (software)";
    } else if (has_extension(extensions, "EGL_EXT_device_drm")) {
      if (const char* file = query_string(list.devices[i], EGL_DRM_DEVICE_FILE_EXT)) {
        name += std::string(" (") + file + ")";
      }
    }
    list.software.push_back(software);
    list.names.push_back(std::move(name));
  }
  return list;
}

std::string lower_trimmed(std::string s) {
  auto blank = [](unsigned char c) { return std::isspace(c) != 0; };
  while (!s.empty() && blank(static_cast<unsigned char>(s.back()))) s.pop_back();
  s.erase(s.begin(), std::find_if(s.begin(), s.end(),
                                  [&](char c) { return !blank(static_cast<unsigned char>(c)); }));
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// A created and current context, or why not (then holding nothing).
struct Attempt {
  DisplayUse display;
  ContextHandle context;  // after the display: goes first
  std::string egl_version;
  std::string failure;
};

Attempt try_candidate(const Candidate& candidate, const char* client_extensions) {
  Attempt attempt;
  auto fail = [&](std::string why) {
    attempt.context.reset();
    attempt.display.reset();
    attempt.failure = std::move(why);
    return std::move(attempt);
  };

  EGLDisplay display = EGL_NO_DISPLAY;
  if (candidate.kind == Kind::kDefault) {
    display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (display == EGL_NO_DISPLAY) return fail(egl_failure("eglGetDisplay"));
  } else {
    if (!has_extension(client_extensions, "EGL_EXT_platform_base")) {
      return fail("EGL_EXT_platform_base missing");
    }
    if (candidate.kind == Kind::kSurfaceless &&
        !has_extension(client_extensions, "EGL_MESA_platform_surfaceless")) {
      return fail("EGL_MESA_platform_surfaceless missing");
    }
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr) return fail("eglGetPlatformDisplayEXT missing");
    display =
        candidate.kind == Kind::kDevice
            ? get_platform_display(EGL_PLATFORM_DEVICE_EXT, candidate.device, nullptr)
            : get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY) return fail(egl_failure("eglGetPlatformDisplayEXT"));
  }

  EGLint major = 0, minor = 0;
  if (!acquire_display(display, &major, &minor)) return fail(egl_failure("eglInitialize"));
  attempt.display = DisplayUse(display);
  attempt.egl_version = std::to_string(major) + "." + std::to_string(minor);

  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  if (!has_extension(extensions, "EGL_KHR_surfaceless_context")) {
    return fail("EGL_KHR_surfaceless_context missing");
  }
  if (major == 1 && minor < 5 && !has_extension(extensions, "EGL_KHR_create_context")) {
    return fail("EGL " + attempt.egl_version + " without EGL_KHR_create_context");
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) return fail(egl_failure("eglBindAPI(OpenGL)"));

  // A config is needed only to satisfy eglCreateContext; nothing is ever drawn to an EGL
  // surface. Prefer a real config (the most widely tested path), else no config at all.
  const EGLint config_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE,
                                      EGL_PBUFFER_BIT, EGL_NONE};
  EGLConfig config = EGL_NO_CONFIG_KHR;
  EGLint configs = 0;
  if (eglChooseConfig(display, config_attributes, &config, 1, &configs) != EGL_TRUE) {
    return fail(egl_failure("eglChooseConfig"));
  }
  if (configs == 0) {
    if (!has_extension(extensions, "EGL_KHR_no_config_context")) {
      return fail("eglChooseConfig found no OpenGL config");
    }
    config = EGL_NO_CONFIG_KHR;
  }

  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                       3,
                                       EGL_CONTEXT_MINOR_VERSION,
                                       3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  attempt.context =
      ContextHandle(display, eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes));
  if (!attempt.context) {
    std::string why = egl_failure("eglCreateContext(OpenGL 3.3 core)");
    // Usually the driver's GL is too old: say which version it does offer, if it makes any.
    // The fallback context goes (released, then destroyed) at the end of this block.
    const ContextHandle fallback(display,
                                 eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr));
    if (fallback &&
        eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, fallback.get()) == EGL_TRUE) {
      const GlFunctions& gl = gl_functions();
      const GLubyte* version = gl.GetString(GL_VERSION);
      const GLubyte* renderer = gl.GetString(GL_RENDERER);
      if (version != nullptr && renderer != nullptr) {
        why = std::string("OpenGL 3.3 core needed, the driver offers ") +
              reinterpret_cast<const char*>(version) + " on " +
              reinterpret_cast<const char*>(renderer) + " (" + why + ")";
      }
    }
    return fail(why);
  }
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, attempt.context.get()) != EGL_TRUE) {
    return fail(egl_failure("eglMakeCurrent(no surface)"));
  }
  return attempt;
}

}  // namespace

std::string egl_device_problem(const std::string& device) {
  const std::string choice = lower_trimmed(device);
  if (choice.empty() || choice == "auto" || choice == "software" || choice == "surfaceless" ||
      choice == "default" || choice == "none")
    return {};
  if (choice.find_first_not_of("0123456789") == std::string::npos && choice.size() <= 9) return {};
  return "got '" + device +
         "' (allowed: auto, software, surfaceless, default, none or a device index 0, 1, ...)";
}

/// The display and the context, declared in that order: the context goes first.
struct EglContext::Egl {
  DisplayUse display;
  ContextHandle context;
};

EglContext::EglContext(const std::string& device) {
  std::string choice = lower_trimmed(device);
  std::string source = "device option";
  if (choice.empty()) {
    const char* env = std::getenv("FLOC_EGL_DEVICE");
    choice = lower_trimmed(env != nullptr ? env : "");
    source = "FLOC_EGL_DEVICE";
  }
  if (choice.empty()) choice = "auto";

  // Client extensions (EGL_NO_DISPLAY); null means EGL 1.4 without EGL_EXT_client_extensions.
  const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (client_extensions == nullptr) eglGetError();  // clear the EGL_BAD_DISPLAY it sets

  std::vector<Candidate> candidates;
  std::vector<std::string> tried;
  DeviceList list;
  if (choice != "none" && choice != "surfaceless" && choice != "default") {
    list = enumerate_devices(client_extensions);
  }
  auto add_devices = [&](bool software) {
    for (std::size_t i = 0; i < list.devices.size(); ++i) {
      if (list.software[i] == software) {
        candidates.push_back({Kind::kDevice, list.devices[i], list.names[i]});
      }
    }
  };
  if (choice == "auto") {
    add_devices(false);
    add_devices(true);
    if (list.devices.empty()) tried.push_back("devices: " + list.problem);
    candidates.push_back({Kind::kSurfaceless, EGL_NO_DEVICE_EXT, "surfaceless"});
    candidates.push_back({Kind::kDefault, EGL_NO_DEVICE_EXT, "default"});
  } else if (choice == "software") {
    add_devices(true);
    if (candidates.empty()) tried.push_back("no software EGL device");
    candidates.push_back({Kind::kSurfaceless, EGL_NO_DEVICE_EXT, "surfaceless"});
  } else if (choice == "surfaceless") {
    candidates.push_back({Kind::kSurfaceless, EGL_NO_DEVICE_EXT, "surfaceless"});
  } else if (choice == "default") {
    candidates.push_back({Kind::kDefault, EGL_NO_DEVICE_EXT, "default"});
  } else if (choice == "none") {
    tried.push_back(source + "=none asks for no display");
  } else {
    char* end = nullptr;
    const long index = std::strtol(choice.c_str(), &end, 10);
    if (end == choice.c_str() || *end != '\0' || index < 0) {
      throw std::runtime_error("EGL: " + source + "=\"" + choice +
                               "\" is not auto, software, surfaceless, default, none or a "
                               "device index");
    }
    if (static_cast<std::size_t>(index) >= list.devices.size() && !list.devices.empty()) {
      // A wrong index among devices that work: the value is wrong, not the installation.
      std::string found;
      for (std::size_t i = 0; i < list.names.size(); ++i)
        found += (i ? ", " : "") + std::to_string(i) + ": " + list.names[i];
      throw std::invalid_argument(
          "EGL: " + source + "=" + choice + " but there " +
          (list.devices.size() == 1
               ? std::string("is 1 EGL device")
               : "are " + std::to_string(list.devices.size()) + " EGL devices") +
          " (" + found +
          ") (allowed: auto, software, surfaceless, default, none or an index below " +
          std::to_string(list.devices.size()) + ")");
    }
    if (static_cast<std::size_t>(index) >= list.devices.size()) {
      std::string found = std::to_string(list.devices.size()) + " device(s)";
      for (const std::string& name : list.names) found += ", " + name;
      if (list.devices.empty()) found += " (" + list.problem + ")";
      tried.push_back(source + "=" + choice + " but eglQueryDevicesEXT found " + found);
    } else {
      const auto i = static_cast<std::size_t>(index);
      candidates.push_back({Kind::kDevice, list.devices[i], list.names[i]});
    }
  }

  for (const Candidate& candidate : candidates) {
    Attempt attempt = try_candidate(candidate, client_extensions);
    if (!attempt.failure.empty()) {
      tried.push_back(candidate.name + ": " + attempt.failure);
      continue;
    }
    egl_ = std::make_unique<Egl>(Egl{std::move(attempt.display), std::move(attempt.context)});
    egl_version_ = attempt.egl_version;
    platform_ = candidate.name;

    const GlFunctions& gl = gl_functions();
    auto text = [&](GLenum name) {
      const GLubyte* s = gl.GetString(name);
      return s != nullptr ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    vendor_ = text(GL_VENDOR);
    renderer_ = text(GL_RENDERER);
    gl_version_ = text(GL_VERSION);
    GLint major = 0, minor = 0, profile = 0;
    gl.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl.GetIntegerv(GL_MINOR_VERSION, &minor);
    gl.GetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
    gl_major_ = major;
    gl_minor_ = minor;
    core_profile_ = (profile & GL_CONTEXT_CORE_PROFILE_BIT) != 0;
    software_ = platform_.find("(software)") != std::string::npos ||
                renderer_.find("llvmpipe") != std::string::npos ||
                renderer_.find("softpipe") != std::string::npos ||
                renderer_.find("swrast") != std::string::npos;
    if (major < 3 || (major == 3 && minor < 3)) {
      const std::string got = gl_version_ + " on " + renderer_;
      egl_.reset();  // released, destroyed, and the display released
      tried.push_back(candidate.name + ": OpenGL 3.3 core needed, got " + got);
      continue;
    }
    return;
  }

  std::string what;
  for (const std::string& t : tried) what += (what.empty() ? "" : "; ") + t;
  throw std::runtime_error("EGL: no usable display (" + what + "); " + kInstallHint);
}

// The context is released if current on this thread and destroyed, then the display released.
EglContext::~EglContext() = default;

void EglContext::make_current() {
  // The bound client API is per thread: a thread that never called eglBindAPI has OpenGL ES.
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    throw std::runtime_error("EGL: " + egl_failure("eglBindAPI(OpenGL)"));
  }
  if (eglMakeCurrent(egl_->display.get(), EGL_NO_SURFACE, EGL_NO_SURFACE, egl_->context.get()) !=
      EGL_TRUE) {
    throw std::runtime_error("EGL: " + egl_failure("eglMakeCurrent(no surface)") +
                             " (is the context current on another thread?)");
  }
}

void EglContext::release_current() {
  eglBindAPI(EGL_OPENGL_API);  // releasing acts on the context of the bound API
  if (eglMakeCurrent(egl_->display.get(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT) !=
      EGL_TRUE) {
    throw std::runtime_error("EGL: " + egl_failure("eglMakeCurrent(release)"));
  }
}

}  // namespace floc
