#include "serve/http_server.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <algorithm>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace floc {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

constexpr std::size_t kDownloadChunkBytes = 64 * 1024;
// After an answer that ends a request early (a refused token, a body too large), what the
// client still sends is read and dropped for this long, at most kLingerBytes, so that
// closing does not reset the connection before the client has read the answer.
constexpr auto kLingerTime = std::chrono::milliseconds(1000);
constexpr std::size_t kLingerBytes = 1 << 20;
// A viewer that sends nothing (not even the answer to a ping) for this long is dropped.
constexpr auto kViewerIdleTimeout = std::chrono::seconds(60);
constexpr std::size_t kMaxViewerMessageBytes = 64 * 1024;

std::string error_json(const std::string& what) {
  return nlohmann::json{{"error", what}}.dump(-1, ' ', false,
                                              nlohmann::json::error_handler_t::replace);
}

std::string host_and_port(const std::string& address, int port) {
  const bool v6 = address.find(':') != std::string::npos;
  return (v6 ? "[" + address + "]" : address) + ":" + std::to_string(port);
}

// One connection. Each operation runs asynchronously on the connection's own io_context
// until it ends: done, failed, or cut off at its deadline (the stream's expiry closes the
// socket, and the operation ends with beast::error::timeout).
struct Connection {
  asio::io_context io;
  beast::tcp_stream stream{io};
  std::string peer;  // the remote address

  // Runs what was started on `io` to its end.
  void run() {
    io.restart();
    io.run();
  }
  // Closes the socket (any pending operation ends at once).
  void close() {
    beast::error_code ignored;
    stream.socket().close(ignored);
  }
};

HttpRequest request_of(const http::request<http::string_body>& req) {
  HttpRequest r;
  r.method = std::string(req.method_string());
  r.target = std::string(req.target());
  r.host = std::string(req[http::field::host]);
  r.origin = std::string(req[http::field::origin]);
  r.authorization = std::string(req[http::field::authorization]);
  r.client = std::string(req["X-Floc-Client"]);
  return r;
}

// Refuses a connection beyond the limits at once, from the accepting thread: best effort,
// never blocking (what the client sent is read first, so that closing does not reset the
// connection before it sees the answer).
void refuse_connection(int fd, const std::string& why) {
  char scratch[4096];
  for (int k = 0; k < 16 && ::recv(fd, scratch, sizeof scratch, MSG_DONTWAIT) > 0; ++k) {
  }
  const std::string body = error_json(why);
  const std::string answer =
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nContent-Length: " +
      std::to_string(body.size()) + "\r\nConnection: close\r\nServer: floc\r\n\r\n" + body;
  [[maybe_unused]] const ssize_t sent =
      ::send(fd, answer.data(), answer.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  ::shutdown(fd, SHUT_WR);
  ::close(fd);
}

}  // namespace

struct HttpServer::Impl {
  ApiHandler& handler;
  LiveControl& frames;
  const ServerLimits limits;
  asio::io_context io;  // the acceptors'
  std::vector<std::unique_ptr<tcp::acceptor>> acceptors;
  std::vector<std::string> listening;
  int port = 0;
  const std::atomic<bool>* stop = nullptr;

  std::mutex m;
  std::condition_variable done;
  std::set<Connection*> open;           // closed at the end (m)
  std::map<std::string, int> per_peer;  // open connections by remote address (m)
  int connections = 0;                  // (m)

  Impl(ApiHandler& h, LiveControl& f, const ServerLimits& l) : handler(h), frames(f), limits(l) {}

  bool stopping() const { return stop && *stop; }
  void accept_from(tcp::acceptor& acceptor);
  void serve(Connection& c);
  bool write(Connection& c, http::response<http::string_body>& res);
  void refuse(Connection& c, unsigned version, int status, const std::string& why);
  void read_failed(Connection& c, const beast::error_code& ec);
  bool answer(Connection& c, const http::request<http::string_body>& req, const HttpResponse& out);
  bool send_file(Connection& c, const http::request<http::string_body>& req,
                 const HttpResponse& out);
  void stream_frames(Connection& c, const http::request<http::string_body>& req);
};

HttpServer::HttpServer(ApiHandler& handler, LiveControl& frames, const std::string& bind, int port,
                       const ServerLimits& limits)
    : HttpServer(handler, frames, std::vector<ListenAddress>{{bind, true}}, port, limits) {}

HttpServer::HttpServer(ApiHandler& handler, LiveControl& frames,
                       const std::vector<ListenAddress>& addresses, int port,
                       const ServerLimits& limits)
    : impl_(std::make_unique<Impl>(handler, frames, limits)) {
  Impl& d = *impl_;
  d.port = port;
  for (const ListenAddress& at : addresses) {
    beast::error_code ec;
    const auto address = asio::ip::make_address(at.address, ec);
    if (ec)
      throw std::runtime_error("--bind " + at.address +
                               ": not an IP address (allowed: e.g. 127.0.0.1, ::1, 0.0.0.0)");
    const tcp::endpoint endpoint(address, static_cast<unsigned short>(d.port));
    auto a = std::make_unique<tcp::acceptor>(d.io);
    a->open(endpoint.protocol(), ec);
    if (!ec) a->set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) a->bind(endpoint, ec);
    if (!ec) a->listen(asio::socket_base::max_listen_connections, ec);
    if (!ec) a->non_blocking(true, ec);  // a client gone between poll and accept: no wait
    if (ec) {
      if (!at.required) continue;
      throw std::runtime_error("cannot listen on " + host_and_port(at.address, d.port) + ": " +
                               ec.message());
    }
    if (d.port == 0) d.port = a->local_endpoint().port();
    d.acceptors.push_back(std::move(a));
    d.listening.push_back(at.address);
  }
  if (d.acceptors.empty()) throw std::runtime_error("floc serve: no address to listen on");
}

HttpServer::~HttpServer() = default;

int HttpServer::port() const {
  return impl_->port;
}

std::vector<std::string> HttpServer::addresses() const {
  return impl_->listening;
}

void HttpServer::run(const std::atomic<bool>& stop) {
  Impl& d = *impl_;
  d.stop = &stop;
  std::vector<pollfd> fds;
  for (const auto& a : d.acceptors) fds.push_back({a->native_handle(), POLLIN, 0});
  while (!stop) {
    for (pollfd& p : fds) p.revents = 0;
    if (::poll(fds.data(), fds.size(), 200) <= 0) continue;
    for (std::size_t i = 0; i < fds.size(); ++i)
      if (fds[i].revents & POLLIN) d.accept_from(*d.acceptors[i]);
  }
  // Close every connection (a pending operation ends at once; one that runs none now sees
  // `stop` within its next deadline or frame) and wait for them to go.
  std::unique_lock lock(d.m);
  while (d.connections > 0) {
    for (Connection* c : d.open) asio::post(c->io, [c] { c->close(); });
    d.done.wait_for(lock, std::chrono::milliseconds(200));
  }
}

void HttpServer::Impl::accept_from(tcp::acceptor& acceptor) {
  beast::error_code ec;
  tcp::socket socket = acceptor.accept(ec);
  if (ec) return;
  const tcp::endpoint remote = socket.remote_endpoint(ec);
  if (ec) return;
  auto c = std::make_unique<Connection>();
  c->peer = remote.address().to_string();
  {
    std::lock_guard lock(m);
    const int from_peer = per_peer.count(c->peer) ? per_peer[c->peer] : 0;
    std::string why;
    if (connections >= limits.max_connections)
      why = "too many connections: " + std::to_string(connections) +
            " open (allowed: " + std::to_string(limits.max_connections) + " at once, " +
            std::to_string(limits.max_connections_per_peer) + " from one address)";
    else if (from_peer >= limits.max_connections_per_peer)
      why = "too many connections from " + c->peer + ": " + std::to_string(from_peer) +
            " open (allowed: " + std::to_string(limits.max_connections_per_peer) +
            " from one address, " + std::to_string(limits.max_connections) + " at once)";
    if (!why.empty()) {
      refuse_connection(socket.release(), why);
      return;
    }
    ++connections;
    ++per_peer[c->peer];
    c->stream.socket().assign(remote.protocol(), socket.release(), ec);
    if (ec) {
      --connections;
      if (--per_peer[c->peer] == 0) per_peer.erase(c->peer);
      return;
    }
    open.insert(c.get());
  }
  std::thread([this, c = std::move(c)] {
    serve(*c);
    std::lock_guard lock(m);
    open.erase(c.get());
    --connections;
    if (--per_peer[c->peer] == 0) per_peer.erase(c->peer);
    done.notify_all();
  }).detach();
}

bool HttpServer::Impl::write(Connection& c, http::response<http::string_body>& res) {
  beast::error_code ec;
  c.stream.expires_after(limits.write_timeout);
  http::async_write(c.stream, res, [&](beast::error_code e, std::size_t) { ec = e; });
  c.run();
  return !ec;
}

void HttpServer::Impl::refuse(Connection& c, unsigned version, int status, const std::string& why) {
  http::response<http::string_body> res{static_cast<http::status>(status), version};
  res.set(http::field::content_type, "application/json");
  res.set(http::field::server, "floc");
  res.set(http::field::connection, "close");
  res.body() = error_json(why);
  res.prepare_payload();
  if (!write(c, res)) return;
  // The rest of the request is not read: drop what still comes for a moment, then close.
  beast::error_code ec;
  c.stream.socket().shutdown(tcp::socket::shutdown_send, ec);
  c.stream.expires_after(kLingerTime);
  std::vector<char> scratch(16 * 1024);
  for (std::size_t total = 0; !ec && total < kLingerBytes;) {
    c.stream.async_read_some(asio::buffer(scratch), [&](beast::error_code e, std::size_t n) {
      ec = e;
      total += n;
    });
    c.run();
  }
}

void HttpServer::Impl::read_failed(Connection& c, const beast::error_code& ec) {
  // Gone, closed at the end, or silent past its deadline (the stream has closed it then):
  // nothing to answer.
  if (ec == beast::error::timeout || ec == http::error::end_of_stream ||
      ec == http::error::partial_message || ec == asio::error::eof ||
      ec == asio::error::connection_reset || ec == asio::error::operation_aborted ||
      ec == asio::error::shut_down || ec == asio::error::bad_descriptor ||
      ec == asio::error::broken_pipe)
    return;
  if (ec == http::error::header_limit)
    return refuse(c, 11, 431,
                  "the request header is larger than " + std::to_string(kMaxHeaderBytes) +
                      " bytes (allowed: up to " + std::to_string(kMaxHeaderBytes) + " bytes)");
  if (ec == http::error::body_limit)
    return refuse(c, 11, 413,
                  "the request body is larger than " + std::to_string(kMaxBodyBytes) +
                      " bytes (allowed: up to " + std::to_string(kMaxBodyBytes) + " bytes)");
  if (ec == http::error::buffer_overflow)
    return refuse(c, 11, 413,
                  "a line of the request (its header, or a chunk's size and extensions) does "
                  "not fit in " +
                      std::to_string(kMaxReadBufferBytes) + " bytes (allowed: a header up to " +
                      std::to_string(kMaxHeaderBytes) + " bytes, a body up to " +
                      std::to_string(kMaxBodyBytes) + " bytes)");
  refuse(c, 11, 400, "malformed HTTP request: " + ec.message() + " (allowed: HTTP/1.1)");
}

void HttpServer::Impl::serve(Connection& c) {
  beast::flat_buffer buffer(kMaxReadBufferBytes);
  while (!stopping()) {
    http::request_parser<http::string_body> parser;
    parser.header_limit(kMaxHeaderBytes);
    parser.body_limit(kMaxBodyBytes);
    beast::error_code ec;
    c.stream.expires_after(limits.header_timeout);
    http::async_read_header(c.stream, buffer, parser,
                            [&](beast::error_code e, std::size_t) { ec = e; });
    c.run();
    if (ec) return read_failed(c, ec);
    const http::request<http::string_body>& req = parser.get();
    HttpRequest r = request_of(req);

    // The token, Host and Origin as soon as the header is in: a body is read only for a
    // request that may be answered.
    int status = 0;
    const std::string why = handler.refuse(r, &status);
    if (!why.empty()) return refuse(c, req.version(), status, why);
    if (websocket::is_upgrade(req) && r.target.substr(0, r.target.find('?')) == "/ws")
      return stream_frames(c, req);

    if (!parser.is_done()) {
      if (beast::iequals(req[http::field::expect], "100-continue")) {
        static const std::string kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
        c.stream.expires_after(limits.write_timeout);
        asio::async_write(c.stream, asio::buffer(kContinue),
                          [&](beast::error_code e, std::size_t) { ec = e; });
        c.run();
        if (ec) return;
      }
      c.stream.expires_after(limits.body_timeout);
      http::async_read(c.stream, buffer, parser, [&](beast::error_code e, std::size_t) { ec = e; });
      c.run();
      if (ec) return read_failed(c, ec);
    }
    r.body = req.body();
    const HttpResponse out = handler.handle(r);
    if (!answer(c, req, out)) return;
    if (!req.keep_alive()) {
      c.stream.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
  }
}

bool HttpServer::Impl::answer(Connection& c, const http::request<http::string_body>& req,
                              const HttpResponse& out) {
  if (!out.file.empty()) return send_file(c, req, out);
  http::response<http::string_body> res{static_cast<http::status>(out.status), req.version()};
  res.set(http::field::content_type, out.content_type);
  res.set(http::field::server, "floc");
  res.set("X-Content-Type-Options", "nosniff");
  for (const auto& [k, v] : out.headers) res.set(k, v);
  res.body() = out.body;
  res.keep_alive(req.keep_alive());
  res.prepare_payload();
  if (req.method() == http::verb::head) res.body().clear();
  return write(c, res);
}

// A download: the header, then the file in chunks of kDownloadChunkBytes, each with its own
// write deadline; no more of it in memory than one chunk.
bool HttpServer::Impl::send_file(Connection& c, const http::request<http::string_body>& req,
                                 const HttpResponse& out) {
  const int fd = ::open(out.file.c_str(), O_RDONLY | O_CLOEXEC);
  struct stat st {};
  if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    if (fd >= 0) ::close(fd);
    HttpResponse missing;
    missing.status = 500;
    missing.body = error_json("cannot read the recording " + out.file);
    return answer(c, req, missing);
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  http::response<http::empty_body> head{static_cast<http::status>(out.status), req.version()};
  head.set(http::field::content_type, out.content_type);
  head.set(http::field::server, "floc");
  head.set("X-Content-Type-Options", "nosniff");
  for (const auto& [k, v] : out.headers) head.set(k, v);
  head.content_length(static_cast<std::uint64_t>(st.st_size));
  head.keep_alive(req.keep_alive());
  http::response_serializer<http::empty_body> serializer{head};
  beast::error_code ec;
  c.stream.expires_after(limits.write_timeout);
  http::async_write_header(c.stream, serializer, [&](beast::error_code e, std::size_t) { ec = e; });
  c.run();
  if (ec) return false;
  if (req.method() == http::verb::head) return true;
  std::vector<char> chunk(kDownloadChunkBytes);
  for (auto left = static_cast<std::uint64_t>(st.st_size); left > 0;) {
    const ssize_t n = ::read(fd, chunk.data(), std::min<std::uint64_t>(chunk.size(), left));
    if (n <= 0) return false;  // the file shrank: the length sent cannot be kept, close
    c.stream.expires_after(limits.write_timeout);
    asio::async_write(c.stream, asio::buffer(chunk.data(), static_cast<std::size_t>(n)),
                      [&](beast::error_code e, std::size_t) { ec = e; });
    c.run();
    if (ec) return false;
    left -= static_cast<std::uint64_t>(n);
  }
  return true;
}

// The WebSocket of one viewer. A read is always pending (so that a close or a ping is
// answered at once, and a message from the viewer is read and dropped); each message sent
// has its own deadline, kept by a timer that closes the socket: the stream's expiry cannot
// be used here, as a write may wait inside Beast behind the answer to a ping.
void HttpServer::Impl::stream_frames(Connection& c, const http::request<http::string_body>& req) {
  websocket::stream<beast::tcp_stream&> ws(c.stream);
  c.stream.expires_never();  // the WebSocket keeps its own time from here
  ws.set_option(websocket::stream_base::timeout{limits.write_timeout, kViewerIdleTimeout, true});
  ws.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(http::field::server, "floc"); }));
  ws.read_message_max(kMaxViewerMessageBytes);
  beast::error_code ec;
  ws.async_accept(req, [&](beast::error_code e) { ec = e; });
  c.run();
  if (ec) return;

  bool gone = false;  // the read ended: the viewer closed, vanished or broke the protocol
  beast::flat_buffer in(kMaxViewerMessageBytes + 1024);
  std::function<void()> read_next = [&] {
    ws.async_read(in, [&](beast::error_code e, std::size_t) {
      if (e) {
        gone = true;
        return;
      }
      in.consume(in.size());
      read_next();
    });
  };
  read_next();

  asio::steady_timer deadline(c.io);
  std::uint64_t messages = 0;  // messages started; the timer closes only for the one running
  bool writing = false;
  // Sends one message; false once it did not go out within the write deadline (the socket
  // is closed then) or failed.
  auto send = [&](const std::string& data, bool text) {
    const std::uint64_t mine = ++messages;
    writing = true;
    beast::error_code result;
    deadline.expires_after(limits.write_timeout);
    deadline.async_wait([&, mine](beast::error_code e) {
      if (!e && writing && messages == mine) c.close();
    });
    ws.text(text);
    ws.async_write(asio::buffer(data), [&](beast::error_code e, std::size_t) {
      result = e;
      writing = false;
      deadline.cancel();
    });
    c.io.restart();
    while (writing && c.io.run_one()) {
    }
    return !result && !gone;
  };

  std::uint64_t last = 0;
  while (!gone && !stopping()) {
    c.io.restart();
    c.io.poll();
    if (gone) break;
    const LiveFrame f = frames.wait_frame(last, 100);
    c.io.restart();
    c.io.poll();
    if (gone || f.id == last || !f.jpeg) continue;
    last = f.id;
    if (!send(f.meta, true) || !send(*f.jpeg, false)) break;
  }
  if (!gone && stopping()) {  // a close handshake, bounded by the handshake timeout
    bool closed = false;
    ws.async_close(websocket::close_code::going_away, [&](beast::error_code) { closed = true; });
    c.io.restart();
    while (!closed && !gone && c.io.run_one()) {
    }
  }
  c.close();
  c.io.restart();
  while (!gone && c.io.run_one()) {  // the pending read ends (aborted) before `in` goes
  }
}

}  // namespace floc
