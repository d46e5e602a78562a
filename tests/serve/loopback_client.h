#pragma once
// A TCP client for the server under test, on loopback only (127.0.0.0/8 and ::1): every
// connect, send and read has its own deadline, so a test never hangs on a server that does
// not answer. It may connect from another loopback address (127.0.0.2, ...) to stand for
// another remote peer, and shrink its receive buffer to stand for a viewer that does not
// read.

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace floc::test {

using Seconds = std::chrono::duration<double>;

/// An HTTP response as read: status 0 if none came (in time, or at all).
struct HttpReply {
  int status = 0;
  std::string head;              ///< status line and header fields
  std::string body;              ///< the body (unless it was only counted)
  std::uint64_t body_bytes = 0;  ///< bytes of body read
  std::uint64_t content_length = 0;
  bool complete = false;  ///< all Content-Length bytes arrived
};

class LoopbackClient {
 public:
  /// Connects to `to`:`port` from the address `from` (any port); `receive_buffer` > 0 sets
  /// SO_RCVBUF before connecting. Throws std::runtime_error after `timeout` or on failure.
  explicit LoopbackClient(int port, const std::string& from = "127.0.0.1",
                          const std::string& to = "", Seconds timeout = Seconds(10),
                          int receive_buffer = 0) {
    const std::string target = to.empty() ? (from == "::1" ? "::1" : "127.0.0.1") : to;
    const bool v6 = target.find(':') != std::string::npos;
    sockaddr_storage local{}, remote{};
    socklen_t length = 0;
    if (v6) {
      auto* l = reinterpret_cast<sockaddr_in6*>(&local);
      auto* r = reinterpret_cast<sockaddr_in6*>(&remote);
      l->sin6_family = r->sin6_family = AF_INET6;
      r->sin6_port = htons(static_cast<std::uint16_t>(port));
      if (inet_pton(AF_INET6, from.c_str(), &l->sin6_addr) != 1 ||
          inet_pton(AF_INET6, target.c_str(), &r->sin6_addr) != 1)
        throw std::runtime_error("not an IPv6 address: " + from + " or " + target);
      length = sizeof(sockaddr_in6);
    } else {
      auto* l = reinterpret_cast<sockaddr_in*>(&local);
      auto* r = reinterpret_cast<sockaddr_in*>(&remote);
      l->sin_family = r->sin_family = AF_INET;
      r->sin_port = htons(static_cast<std::uint16_t>(port));
      if (inet_pton(AF_INET, from.c_str(), &l->sin_addr) != 1 ||
          inet_pton(AF_INET, target.c_str(), &r->sin_addr) != 1)
        throw std::runtime_error("not an IPv4 address: " + from + " or " + target);
      length = sizeof(sockaddr_in);
    }
    fd_ = ::socket(v6 ? AF_INET6 : AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    if (receive_buffer > 0)
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&local), length) != 0) fail("bind to " + from);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&remote), length) != 0) {
      if (errno != EINPROGRESS) fail("connect");
      if (!wait(POLLOUT, timeout)) fail("connect: no answer in time");
      int error = 0;
      socklen_t size = sizeof error;
      ::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &error, &size);
      if (error != 0) {
        errno = error;
        fail("connect");
      }
    }
  }
  ~LoopbackClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  LoopbackClient(const LoopbackClient&) = delete;
  LoopbackClient& operator=(const LoopbackClient&) = delete;

  /// Sends every byte within `timeout`; false if the server closed or it did not go out.
  bool send(const std::string& bytes, Seconds timeout = Seconds(10)) {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    for (std::size_t at = 0; at < bytes.size();) {
      const ssize_t n = ::send(fd_, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
      if (n > 0) {
        at += static_cast<std::size_t>(n);
      } else if (n < 0 && errno == EAGAIN) {
        if (!wait(POLLOUT, Seconds(end - Clock::now()))) return false;
      } else if (n < 0 && errno != EINTR) {
        return false;
      }
    }
    return true;
  }

  enum class Read { kData, kClosed, kTimeout };
  /// Appends what arrives within `timeout` to `into`: kData, kClosed (the server closed or
  /// reset the connection) or kTimeout (nothing came, still open).
  Read read_some(std::string& into, Seconds timeout) {
    if (!wait(POLLIN, timeout)) return Read::kTimeout;
    char buf[64 * 1024];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n > 0) {
      into.append(buf, static_cast<std::size_t>(n));
      return Read::kData;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return Read::kData;
    return Read::kClosed;
  }

  /// Whether the server closes the connection within `timeout` (what comes meanwhile is
  /// read and dropped).
  bool closed_within(Seconds timeout) {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    for (std::string dropped; Clock::now() < end; dropped.clear())
      if (read_some(dropped, Seconds(end - Clock::now())) == Read::kClosed) return true;
    return false;
  }

  /// One response within `timeout`; with `keep_body` false its body is counted, not kept.
  HttpReply read_reply(Seconds timeout = Seconds(20), bool keep_body = true) {
    HttpReply reply;
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    std::string data = std::move(pending_);
    pending_.clear();
    std::size_t head_end;
    while ((head_end = data.find("\r\n\r\n")) == std::string::npos)
      if (Clock::now() >= end || read_some(data, Seconds(end - Clock::now())) != Read::kData)
        return reply;
    reply.head = data.substr(0, head_end + 2);
    data.erase(0, head_end + 4);
    if (reply.head.rfind("HTTP/1.", 0) == 0 && reply.head.size() > 12)
      reply.status = std::atoi(reply.head.c_str() + 9);
    const std::string lower = lowercase(reply.head);
    const std::size_t cl = lower.find("\r\ncontent-length:");
    if (cl != std::string::npos)
      reply.content_length = std::strtoull(lower.c_str() + cl + 17, nullptr, 10);
    auto take = [&](std::string& from) {
      const std::uint64_t want = reply.content_length - reply.body_bytes;
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(want, from.size()));
      if (keep_body) reply.body.append(from, 0, n);
      reply.body_bytes += n;
      pending_.append(from, n, std::string::npos);  // the next response's start
      from.clear();
    };
    take(data);
    while (reply.body_bytes < reply.content_length && Clock::now() < end) {
      std::string more;
      if (read_some(more, Seconds(end - Clock::now())) != Read::kData) break;
      take(more);
    }
    reply.complete = reply.body_bytes == reply.content_length;
    return reply;
  }

  /// Sends `bytes` in pieces of `piece` bytes, `times` times over, while watching for an
  /// answer: stops sending at the first byte back (or once sending fails) and returns the
  /// reply (status 0 if none within `timeout`), and in `sent` how much went out.
  HttpReply send_until_reply(const std::string& piece, std::size_t times, std::uint64_t& sent,
                             Seconds timeout = Seconds(20)) {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    sent = 0;
    for (std::size_t k = 0; k < times && Clock::now() < end;) {
      pollfd p{fd_, POLLIN | POLLOUT, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      if (p.revents & (POLLIN | POLLHUP | POLLERR)) break;  // an answer, or closed
      const ssize_t n = ::send(fd_, piece.data(), piece.size(), MSG_NOSIGNAL);
      if (n < 0 && errno != EAGAIN && errno != EINTR) break;
      if (n > 0) sent += static_cast<std::uint64_t>(n);
      if (n == static_cast<ssize_t>(piece.size())) ++k;
    }
    return read_reply(Seconds(std::max(0.0, Seconds(end - Clock::now()).count())) + Seconds(1));
  }

  int fd() const { return fd_; }

 private:
  using Clock = std::chrono::steady_clock;

  bool wait(short events, Seconds timeout) {
    pollfd p{fd_, events, 0};
    const int ms = static_cast<int>(std::max(0.0, timeout.count()) * 1000);
    return ::poll(&p, 1, ms) > 0;
  }
  [[noreturn]] void fail(const std::string& what) {
    const std::string message = what + ": " + std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(message);
  }
  static std::string lowercase(std::string s) {
    for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return s;
  }

  int fd_ = -1;
  std::string pending_;  // bytes read past the last response
};

/// A whole request, its reply (within `timeout`).
inline HttpReply http_request(int port, const std::string& request,
                              const std::string& from = "127.0.0.1",
                              Seconds timeout = Seconds(20)) {
  LoopbackClient c(port, from);
  if (!c.send(request, timeout)) return {};
  return c.read_reply(timeout);
}

}  // namespace floc::test
