#include "serve/http_server.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace floc {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

const char* reason(int status) {
  return http::obsolete_reason(static_cast<http::status>(status)).data();
}

void set_timeouts(int fd, int seconds) {
  timeval tv{seconds, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

}  // namespace

struct HttpServer::Impl {
  ApiHandler& handler;
  LiveControl& frames;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  std::mutex m;
  std::condition_variable done;
  std::set<int> open;  // sockets of live connections (shut down at the end)
  int connections = 0;
  const std::atomic<bool>* stop = nullptr;

  Impl(ApiHandler& h, LiveControl& f) : handler(h), frames(f) {}

  void serve(tcp::socket socket);
  void stream_frames(websocket::stream<tcp::socket>& ws);
};

HttpServer::HttpServer(ApiHandler& handler, LiveControl& frames, const std::string& bind, int port)
    : impl_(std::make_unique<Impl>(handler, frames)) {
  beast::error_code ec;
  const auto address = asio::ip::make_address(bind, ec);
  if (ec) throw std::runtime_error("--bind " + bind + ": not an IP address (e.g. 127.0.0.1)");
  const tcp::endpoint at(address, static_cast<unsigned short>(port));
  auto& a = impl_->acceptor;
  a.open(at.protocol(), ec);
  if (!ec) a.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(at, ec);
  if (!ec) a.listen(asio::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + bind + ":" + std::to_string(port) + ": " +
                             ec.message());
}

HttpServer::~HttpServer() = default;

int HttpServer::port() const {
  return impl_->acceptor.local_endpoint().port();
}

void HttpServer::run(const std::atomic<bool>& stop) {
  Impl& d = *impl_;
  d.stop = &stop;
  while (!stop) {
    pollfd p{d.acceptor.native_handle(), POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    beast::error_code ec;
    tcp::socket socket(d.io);
    d.acceptor.accept(socket, ec);
    if (ec) continue;
    {
      std::lock_guard lock(d.m);
      if (d.connections >= kMaxConnections) {
        http::response<http::string_body> busy{http::status::service_unavailable, 11};
        busy.set(http::field::content_type, "application/json");
        busy.body() = R"j({"error": "too many connections (allowed: 64 at once)"})j";
        busy.prepare_payload();
        http::write(socket, busy, ec);
        continue;
      }
      ++d.connections;
      d.open.insert(socket.native_handle());
    }
    std::thread([&d, s = std::move(socket)]() mutable {
      const int fd = s.native_handle();
      d.serve(std::move(s));
      std::lock_guard lock(d.m);
      d.open.erase(fd);
      --d.connections;
      d.done.notify_all();
    }).detach();
  }
  // Wake every connection (blocked reads end at once) and wait for them to go.
  std::unique_lock lock(d.m);
  for (int fd : d.open) ::shutdown(fd, SHUT_RDWR);
  d.done.wait_for(lock, std::chrono::seconds(5), [&] { return d.connections == 0; });
}

void HttpServer::Impl::serve(tcp::socket socket) {
  set_timeouts(socket.native_handle(), 15);
  beast::flat_buffer buffer;
  beast::error_code ec;
  for (;;) {
    http::request_parser<http::string_body> parser;
    parser.body_limit(kMaxBodyBytes);
    parser.header_limit(16 * 1024);
    http::read(socket, buffer, parser, ec);
    if (ec == http::error::end_of_stream || ec == asio::error::eof ||
        ec == asio::error::connection_reset || ec == asio::error::operation_aborted ||
        ec == asio::error::would_block || ec == asio::error::timed_out ||
        ec == asio::error::shut_down || ec == asio::error::bad_descriptor)
      return;
    if (ec) {  // malformed: say so and close
      const int status = ec == http::error::body_limit     ? 413
                         : ec == http::error::header_limit ? 431
                                                           : 400;
      http::response<http::string_body> res{static_cast<http::status>(status), 11};
      res.set(http::field::content_type, "application/json");
      res.set(http::field::connection, "close");
      res.body() = "{\"error\": \"" + std::string(reason(status)) +
                   (status == 413 ? " (allowed: bodies up to 65536 bytes)" : "") + "\"}";
      res.prepare_payload();
      http::write(socket, res, ec);
      return;
    }
    auto& req = parser.get();
    HttpRequest r;
    r.method = std::string(req.method_string());
    r.target = std::string(req.target());
    r.host = std::string(req[http::field::host]);
    r.origin = std::string(req[http::field::origin]);
    r.authorization = std::string(req[http::field::authorization]);
    r.client = std::string(req["X-Floc-Client"]);
    r.body = req.body();

    if (websocket::is_upgrade(req) && r.target.substr(0, r.target.find('?')) == "/ws") {
      int status = 0;
      const std::string why = handler.refuse(r, &status);
      if (!why.empty()) {
        http::response<http::string_body> res{static_cast<http::status>(status), req.version()};
        res.set(http::field::content_type, "application/json");
        res.body() = "{\"error\": \"refused\"}";
        res.prepare_payload();
        http::write(socket, res, ec);
        return;
      }
      websocket::stream<tcp::socket> ws(std::move(socket));
      ws.accept(req, ec);
      if (ec) return;
      stream_frames(ws);
      return;
    }

    const HttpResponse out = handler.handle(r);
    http::response<http::string_body> res{static_cast<http::status>(out.status), req.version()};
    res.set(http::field::content_type, out.content_type);
    res.set(http::field::server, "floc");
    res.set("X-Content-Type-Options", "nosniff");
    for (const auto& [k, v] : out.headers) res.set(k, v);
    if (!out.file.empty()) {
      std::ifstream in(out.file, std::ios::binary);
      std::stringstream s;
      s << in.rdbuf();
      res.body() = s.str();
    } else {
      res.body() = out.body;
    }
    res.keep_alive(req.keep_alive());
    res.prepare_payload();
    if (req.method() == http::verb::head) res.body().clear();
    http::write(socket, res, ec);
    if (ec || !req.keep_alive() || (stop && *stop)) return;
  }
}

void HttpServer::Impl::stream_frames(websocket::stream<tcp::socket>& ws) {
  std::uint64_t last = 0;
  beast::error_code ec;
  const int fd = ws.next_layer().native_handle();
  while (!(stop && *stop)) {
    // What the viewer sent (a close, a ping, a message): read between frames, so that a
    // close is answered and the connection ends.
    pollfd p{fd, POLLIN, 0};
    while (::poll(&p, 1, 0) > 0) {
      if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) return;
      beast::flat_buffer in;
      ws.read(in, ec);
      if (ec) return;  // closed (answered by Beast) or broken
    }
    const LiveFrame f = frames.wait_frame(last, 100);
    if (f.id == last || !f.jpeg) continue;
    last = f.id;
    ws.text(true);
    ws.write(asio::buffer(f.meta), ec);
    if (ec) return;
    ws.binary(true);
    ws.write(asio::buffer(*f.jpeg), ec);
    if (ec) return;
  }
  ws.close(websocket::close_code::going_away, ec);
}

}  // namespace floc
