#include "app/serve_command.h"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "pipeline/output.h"
#include "pipeline/signals.h"
#include "record/mp4_encoder.h"
#include "render/data_dir.h"
#include "serve/addresses.h"
#include "serve/api.h"
#include "serve/http_server.h"
#include "serve/live_session.h"

namespace floc {

int serve_command(const Scene& scene, const ServeOptions& options) {
  // The command line checks these; a caller of this function gets the same lines (exit 2).
  if (const std::string why = bind_problem(options.bind); !why.empty())
    throw std::invalid_argument("--bind: " + why);
  for (const std::string& name : options.host_names)
    if (const std::string why = host_name_problem(name); !why.empty())
      throw std::invalid_argument("--host: " + why);
  check_fits_in_memory(scene, true);
  check_color_columns(scene, nullptr, "");
  const std::string dir = output_dir(scene, options.job);
  install_stop_handlers();
  set_ffmpeg_log_verbose(false);
  std::signal(SIGPIPE, SIG_IGN);  // a viewer that left: the write fails, the server goes on
  LiveLimits limits;
  limits.max_recording_minutes = options.max_recording_minutes;
  limits.max_recording_mb = options.max_recording_mb;
  LiveSession session(scene, options.egl_device, dir, limits);
  const std::string token = random_token();
  // Listen first (port 0 picks one; a port in use fails before the session starts), then
  // accept the Host names that reach what it listens on.
  ApiHandler handler(session, token, {},
                     data_directory("assets", "FLOC_ASSET_DIR", FLOC_ASSET_DIR) + "/serve");
  HttpServer server(handler, session, listen_addresses(options.bind), options.port);
  const std::vector<std::string> listening = server.addresses();
  const std::vector<std::string> hosts =
      accepted_hosts(listening, server.port(), options.host_names);
  handler.set_hosts(hosts);
  session.start();
  const std::string url =
      "http://" + url_authority(url_address(listening.front()), server.port()) + "/?token=" + token;
  if (!is_loopback_bind(options.bind)) {
    std::string names;
    for (const std::string& h : hosts) names += (names.empty() ? "" : ", ") + h;
    std::cerr << "floc: warning: --bind " << options.bind
              << " serves this session beyond this machine over plain HTTP: the token crosses "
                 "the network unencrypted, and anyone who sees it can steer the session (put a "
                 "TLS reverse proxy in front for more; Host names accepted: "
              << names << ")\n";
  }
  std::cout << "floc serve: " << session.gl_description() << "\nserving " << url
            << "\n(Ctrl-C stops; recordings go to " << dir << ")" << std::endl;
  if (!options.url_file.empty()) write_private_file_atomic(options.url_file, url + "\n");
  std::atomic<bool> stop{false};
  std::thread watch([&] {
    while (!stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stop = true;
  });
  server.run(stop);
  watch.join();
  session.stop();
  return kExitOk;
}

}  // namespace floc
