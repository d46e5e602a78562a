#pragma once
// The sockets of `floc serve` (Boost.Beast, a thread per connection): HTTP/1.1 requests go
// to the ApiHandler, `GET /ws` becomes a WebSocket on which the newest frame is sent as a
// text message (its JSON line) and a binary one (the JPEG) whenever there is a new one; a
// slow viewer skips frames instead of queueing them.
//
// Every operation on a connection has a deadline (ServerLimits): each runs asynchronously
// on the connection's own io_context, and a beast::tcp_stream expiry (or, for a WebSocket
// message, a timer) closes the socket when the deadline passes. A blocking socket with
// SO_RCVTIMEO would not do: asio polls again without a timeout. Memory before the token is
// bounded: the read buffer has a maximum (kMaxReadBufferBytes), the header is read alone
// (kMaxHeaderBytes), the token, Host and Origin are checked at once, and only then is a
// body read (kMaxBodyBytes). Downloads stream from disk in chunks. At most
// max_connections are served at once, max_connections_per_peer from one remote address
// (503 beyond).

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "serve/api.h"

namespace floc {

inline constexpr int kMaxConnections = 64;
inline constexpr int kMaxConnectionsPerPeer = 32;
/// A connection's read buffer holds at most this: a header and a body at their limits.
/// Anything that needs more (a chunk line with a huge extension) is refused (413).
inline constexpr std::size_t kMaxReadBufferBytes = kMaxHeaderBytes + kMaxBodyBytes;

/// The deadlines and connection limits of the server; tests shorten them.
struct ServerLimits {
  /// A request's header must have arrived this long after the server began waiting for it
  /// (on a kept-alive connection: after the previous answer).
  std::chrono::milliseconds header_timeout{10000};
  /// Its body, this long after the header.
  std::chrono::milliseconds body_timeout{10000};
  /// Each write: an answer, 64 KiB of a download, one WebSocket message (a viewer that does
  /// not read is dropped and its slot freed).
  std::chrono::milliseconds write_timeout{10000};
  int max_connections = kMaxConnections;
  int max_connections_per_peer = kMaxConnectionsPerPeer;  ///< per remote address, < the above
};

/// An address to listen on and whether the server may go on without it (::1 next to
/// 127.0.0.1 on a machine without IPv6).
struct ListenAddress {
  std::string address;
  bool required = true;
};

class HttpServer {
 public:
  /// Listens on `bind`:`port` (port 0: any free one). Throws std::runtime_error naming the
  /// address if it cannot.
  HttpServer(ApiHandler& handler, LiveControl& frames, const std::string& bind, int port,
             const ServerLimits& limits = {});
  /// Listens on every address at one port: the first's (`port`, or a free one for 0), then
  /// the same port on the others. A required address that cannot be listened on throws
  /// std::runtime_error naming it; an optional one is left out.
  HttpServer(ApiHandler& handler, LiveControl& frames, const std::vector<ListenAddress>& addresses,
             int port, const ServerLimits& limits = {});
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const;
  /// The addresses it listens on, as given ("127.0.0.1", "::1").
  std::vector<std::string> addresses() const;
  /// Serves until `stop` is set (polled every 200 ms); then closes every connection and
  /// waits for them to end (each is bounded by its deadlines).
  void run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace floc
