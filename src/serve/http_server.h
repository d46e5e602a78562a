#pragma once
// The sockets of `floc serve` (Boost.Beast, blocking, a thread per connection): HTTP/1.1
// requests go to the ApiHandler, `GET /ws` becomes a WebSocket on which the newest frame is
// sent as a text message (its JSON line) and a binary one (the JPEG) whenever there is a new
// one; a slow viewer skips frames instead of queueing them. Malformed requests get 400,
// bodies over kMaxBodyBytes 413, idle connections are closed after a timeout, and at most
// kMaxConnections are served at once (503 beyond).

#include <atomic>
#include <memory>
#include <string>

#include "serve/api.h"

namespace floc {

inline constexpr int kMaxConnections = 64;

class HttpServer {
 public:
  /// Listens on `bind`:`port` (port 0: any free one). Throws std::runtime_error naming the
  /// address if it cannot.
  HttpServer(ApiHandler& handler, LiveControl& frames, const std::string& bind, int port);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const;
  /// Serves until `stop` is set (polled every 200 ms); then closes every connection.
  void run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace floc
