#pragma once
// The HTTP API of `floc serve` as a plain function of a request: the checks of every request
// (token, Host, Origin, control), the routes, JSON in and out. No sockets here (http_server.h
// carries bytes), so tests and the fuzz target call it directly.
//
// Every request needs the session's token: `?token=T` in the URL or `Authorization: Bearer
// T`. Host must be one the server is reached as (set_hosts: 127.0.0.1:PORT, localhost:PORT,
// [::1]:PORT for what it listens on, see serve/addresses.h, and --host names), and an Origin
// header, when present, must be http://HOST or https://HOST of one of those: another web
// page in the same browser cannot steer the session or read from it, by a cross-site
// request or by DNS rebinding. State-changing requests are POSTs; one viewer
// (X-Floc-Client id) controls at a time, the others get 409 until it has been silent for
// kControlLeaseSeconds. Only an accepted change (a 2xx answer) takes or renews control: a
// refused one (4xx, 5xx) leaves it where it was.

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "serve/live_control.h"

namespace floc {

struct HttpRequest {
  std::string method;                               ///< "GET", "POST", ...
  std::string target;                               ///< path and query, "/api/state?token=..."
  std::string host, origin, authorization, client;  ///< headers (client: X-Floc-Client)
  std::string body;
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::string file;  ///< when set, the body is this file's contents (downloads)
  std::vector<std::pair<std::string, std::string>> headers;
};

/// Bodies larger than this are refused (413) before they are read.
inline constexpr std::size_t kMaxBodyBytes = 64 * 1024;
/// Request headers (request line and fields) larger than this are refused (431).
inline constexpr std::size_t kMaxHeaderBytes = 16 * 1024;
inline constexpr double kControlLeaseSeconds = 10;
/// The most steps one POST /api/step may ask for (more: 400).
inline constexpr std::int64_t kMaxStepsPerRequest = 10'000'000;

class ApiHandler {
 public:
  /// `hosts`: the Host values accepted ("127.0.0.1:8080", ...). `assets_dir`: the page.
  ApiHandler(LiveControl& control, std::string token, std::vector<std::string> hosts,
             std::string assets_dir);

  HttpResponse handle(const HttpRequest& request);
  /// The token, Host and Origin checks alone (for the WebSocket upgrade): "" when allowed,
  /// else the HTTP status and reason, e.g. "403 the Origin ... is not this server".
  std::string refuse(const HttpRequest& request, int* status) const;

  const std::string& token() const { return token_; }
  /// Sets the accepted Host values (once the server knows its port; before any request).
  void set_hosts(std::vector<std::string> hosts) { hosts_ = std::move(hosts); }

 private:
  HttpResponse route(const HttpRequest& request, const std::string& path);
  // The state-changing POSTs, after the control check.
  HttpResponse change(const HttpRequest& request, const std::string& path);
  // No other viewer holds control (control_mutex_ not held).
  bool may_control(const std::string& client);
  // `client` holds control from now (after an accepted change).
  void take_control(const std::string& client);
  // A viewer holds control and was heard from within kControlLeaseSeconds (control_mutex_).
  bool lease_held(std::chrono::steady_clock::time_point now) const;

  LiveControl& control_;
  std::string token_;
  std::vector<std::string> hosts_;
  std::string assets_;
  std::mutex change_mutex_;  // one change at a time: control check, change, lease
  std::mutex control_mutex_;
  std::string controller_;
  bool controlled_ = false;
  std::chrono::steady_clock::time_point controller_seen_{};
};

/// A random token of 32 hex digits from the OS's entropy source.
std::string random_token();

/// A JSON value as the TOML text of a scene value (number, string, boolean, array of
/// numbers); throws std::invalid_argument for others.
std::string toml_text_of_json(const std::string& json_value);

}  // namespace floc
