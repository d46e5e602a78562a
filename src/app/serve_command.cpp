#include "app/serve_command.h"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "app/output.h"
#include "app/signals.h"
#include "record/mp4_encoder.h"
#include "render/data_dir.h"
#include "serve/api.h"
#include "serve/http_server.h"
#include "serve/live_session.h"

namespace floc {

int serve_command(const Scene& scene, const ServeOptions& options) {
  check_fits_in_memory(scene, true);
  const std::string dir = output_dir(scene, options.job);
  install_stop_handlers();
  set_ffmpeg_log_verbose(false);
  std::signal(SIGPIPE, SIG_IGN);  // a viewer that left: the write fails, the server goes on
  LiveLimits limits;
  limits.max_recording_minutes = options.max_recording_minutes;
  limits.max_recording_mb = options.max_recording_mb;
  LiveSession session(scene, options.egl_device, dir, limits);
  session.start();
  const bool loopback =
      options.bind == "127.0.0.1" || options.bind == "::1" || options.bind == "localhost";
  const std::string bind = options.bind == "localhost" ? "127.0.0.1" : options.bind;
  const std::string token = random_token();
  // Listen first (port 0 picks one), then accept the Host names that reach that port.
  ApiHandler handler(session, token, {},
                     data_directory("assets", "FLOC_ASSET_DIR", FLOC_ASSET_DIR) + "/serve");
  HttpServer server(handler, session, bind, options.port);
  const std::string port = std::to_string(server.port());
  std::vector<std::string> hosts = {"127.0.0.1:" + port, "localhost:" + port, "[::1]:" + port};
  if (!loopback)
    hosts.push_back((bind.find(':') != std::string::npos ? "[" + bind + "]" : bind) + ":" + port);
  handler.set_hosts(hosts);
  if (!loopback)
    std::cerr << "floc: warning: --bind " << options.bind
              << " serves this session beyond this machine; anyone with the URL (token) can "
                 "steer it\n";
  const std::string url = "http://" + hosts.front() + "/?token=" + token;
  std::cout << "floc serve: " << session.gl_description() << "\nserving " << url
            << "\n(Ctrl-C stops; recordings go to " << dir << ")" << std::endl;
  if (!options.url_file.empty()) write_file_atomic(options.url_file, url + "\n");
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
