#pragma once
// `floc serve SCENE.toml`: the scene live in a browser (src/serve/).

#include <string>
#include <vector>

#include "pipeline/pipeline.h"
#include "scene/scene.h"

namespace floc {

struct ServeOptions {
  JobOptions job;  ///< out_dir: where recordings go (default out/<scene name>)
  std::string bind = "127.0.0.1";
  /// Host names to accept besides the addresses listened on (--host; a reverse proxy's).
  std::vector<std::string> host_names;
  int port = 8080;         ///< 0: any free port
  std::string egl_device;  ///< "" = $FLOC_EGL_DEVICE or auto
  /// Prints "serving URL" then this file gets the URL (tests and scripts wait for it).
  std::string url_file;
  /// A recording ends by itself at this length (minutes of movie) or size (MiB).
  double max_recording_minutes = 60;
  double max_recording_mb = 2048;
};

/// Serves until SIGINT/SIGTERM. Returns an ExitCode.
int serve_command(const Scene& scene, const ServeOptions& options);

}  // namespace floc
