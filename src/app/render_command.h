#pragma once
// `floc render`: simulate a scene and record it (MP4, PNG frames, a two-panel still).

#include <string>

#include "app/run_command.h"
#include "scene/scene.h"

namespace floc {

/// Options of `floc render` beyond those of `floc run`.
struct RenderOptions {
  JobOptions job;
  std::string egl_device;  ///< "" = $FLOC_EGL_DEVICE or auto
};

/// Renders the scene; prints the files written. Returns an ExitCode.
int render_command(const Scene& scene, const RenderOptions& options);

}  // namespace floc
