#include "serve/api.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "scene/scene.h"

namespace floc {

namespace {

using Json = nlohmann::json;

HttpResponse json_response(int status, const Json& body) {
  HttpResponse r;
  r.status = status;
  r.body = body.dump(-1, ' ', false, Json::error_handler_t::replace);  // any bytes in, UTF-8 out
  return r;
}

HttpResponse error(int status, const std::string& what) {
  return json_response(status, Json{{"error", what}});
}

// "%41" -> "A", "+" -> " ".
std::string url_decode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i] == '+' ? ' ' : s[i];
    }
  }
  return out;
}

std::string query_value(const std::string& target, const std::string& name) {
  const std::size_t q = target.find('?');
  if (q == std::string::npos) return {};
  std::istringstream in(target.substr(q + 1));
  for (std::string pair; std::getline(in, pair, '&');) {
    const std::size_t eq = pair.find('=');
    if (url_decode(pair.substr(0, eq)) == name)
      return eq == std::string::npos ? "" : url_decode(pair.substr(eq + 1));
  }
  return {};
}

// Constant-time comparison: the time taken does not say how much of the token was right.
bool same_secret(const std::string& a, const std::string& b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned>(a[i]) ^ static_cast<unsigned>(i < b.size() ? b[i] : 0);
  return diff == 0;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string toml_string(const std::string& v) {
  std::string out = "\"";
  for (char c : v) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x",
                    static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string toml_of(const Json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return v.dump();
  if (v.is_number_float()) return shortest_float_text(v.get<double>());
  if (v.is_string()) return toml_string(v.get<std::string>());
  if (v.is_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_number()) throw std::invalid_argument("arrays may hold numbers only");
      out += (i ? ", " : "") + toml_of(v[i]);
    }
    return out + "]";
  }
  throw std::invalid_argument("a value must be a number, a string, true/false or an array");
}

const char* content_type_of(const std::string& path) {
  if (path.size() >= 5 && path.compare(path.size() - 5, 5, ".html") == 0)
    return "text/html; charset=utf-8";
  if (path.size() >= 3 && path.compare(path.size() - 3, 3, ".js") == 0)
    return "text/javascript; charset=utf-8";
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".css") == 0)
    return "text/css; charset=utf-8";
  return "application/octet-stream";
}

}  // namespace

std::string random_token() {
  std::random_device rd;  // /dev/urandom on Linux
  char buf[40];
  std::snprintf(buf, sizeof buf, "%08x%08x%08x%08x", rd(), rd(), rd(), rd());
  return buf;
}

std::string toml_text_of_json(const std::string& json_value) {
  const Json v = Json::parse(json_value, nullptr, false);
  if (v.is_discarded()) throw std::invalid_argument("not JSON");
  return toml_of(v);
}

ApiHandler::ApiHandler(LiveControl& control, std::string token, std::vector<std::string> hosts,
                       std::string assets_dir)
    : control_(control),
      token_(std::move(token)),
      hosts_(std::move(hosts)),
      assets_(std::move(assets_dir)) {}

std::string ApiHandler::refuse(const HttpRequest& r, int* status) const {
  if (std::find(hosts_.begin(), hosts_.end(), r.host) == hosts_.end()) {
    *status = 403;
    std::string allowed;
    for (const std::string& h : hosts_) allowed += (allowed.empty() ? "" : ", ") + h;
    return "Host '" + r.host + "' is not this server (allowed: " +
           (allowed.empty() ? std::string("none yet") : allowed) + ")";
  }
  if (!r.origin.empty()) {
    bool ok = false;  // this server's page, or the same names through a TLS reverse proxy
    for (const std::string& h : hosts_)
      ok = ok || r.origin == "http://" + h || r.origin == "https://" + h;
    if (!ok) {
      *status = 403;
      return "requests from the page at '" + r.origin +
             "' are refused (allowed: this server's own page)";
    }
  }
  std::string token = query_value(r.target, "token");
  if (token.empty() && r.authorization.rfind("Bearer ", 0) == 0) token = r.authorization.substr(7);
  if (!same_secret(token, token_)) {
    *status = 401;
    return token.empty() ? "the token is missing (allowed: ?token=T or Authorization: Bearer T, "
                           "as printed when floc serve started)"
                         : "the token is wrong (allowed: the one printed when floc serve started)";
  }
  return {};
}

bool ApiHandler::lease_held(std::chrono::steady_clock::time_point now) const {
  return controlled_ &&
         std::chrono::duration<double>(now - controller_seen_).count() < kControlLeaseSeconds;
}

bool ApiHandler::may_control(const std::string& client) {
  std::lock_guard lock(control_mutex_);
  return !lease_held(std::chrono::steady_clock::now()) || client == controller_;
}

void ApiHandler::take_control(const std::string& client) {
  std::lock_guard lock(control_mutex_);
  controller_ = client;
  controlled_ = true;
  controller_seen_ = std::chrono::steady_clock::now();
}

namespace {

// The answer of `f`, or the error its exception stands for.
template <class F>
HttpResponse answer(F&& f) {
  try {
    return f();
  } catch (const SceneError& e) {
    return error(400, e.what());
  } catch (const ConflictError& e) {
    return error(409, e.what());
  } catch (const UnavailableError& e) {
    return error(503, e.what());
  } catch (const std::exception& e) {
    return error(500, e.what());
  }
}

}  // namespace

HttpResponse ApiHandler::handle(const HttpRequest& request) {
  int status = 0;
  const std::string why = refuse(request, &status);
  if (!why.empty()) return error(status, why);
  std::string path = request.target.substr(0, request.target.find('?'));
  return answer([&] { return route(request, path); });
}

HttpResponse ApiHandler::route(const HttpRequest& r, const std::string& path) {
  const bool get = r.method == "GET" || r.method == "HEAD", post = r.method == "POST";
  // The page and its files (the token is handed to the page in its URL).
  if (path == "/" || path == "/index.html" || path == "/app.js" || path == "/style.css") {
    if (!get) return error(405, r.method + " " + path + " is not allowed (allowed: GET)");
    const std::string file = assets_ + (path == "/" ? "/index.html" : path);
    HttpResponse out;
    out.body = read_file(file);
    if (out.body.empty()) return error(500, "cannot read " + file);
    out.content_type = content_type_of(file);
    out.headers.emplace_back("Cache-Control", "no-store");
    return out;
  }
  struct Route {
    const char* path;
    bool post;
  };
  static const Route routes[] = {
      {"/api/state", false},       {"/api/scene.toml", false}, {"/api/frame.png", false},
      {"/api/frame.jpg", false},   {"/api/recordings", false}, {"/api/set", true},
      {"/api/pause", true},        {"/api/resume", true},      {"/api/step", true},
      {"/api/record/start", true}, {"/api/record/stop", true}, {"/api/control", true},
      {"/api/restart", true}};
  const Route* found = nullptr;
  for (const Route& rt : routes)
    if (path == rt.path) found = &rt;
  if (!found && path.rfind("/recordings/", 0) == 0) {
    if (!get) return error(405, r.method + " " + path + " is not allowed (allowed: GET)");
    const std::string name = path.substr(12);
    const std::string file = control_.recording_path(name);
    if (file.empty())
      return error(404,
                   "no recording named '" + name + "' (allowed: a name GET /api/recordings lists)");
    HttpResponse out;
    out.content_type = "video/mp4";
    out.file = file;
    out.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + name + "\"");
    return out;
  }
  if (!found)
    return error(404, "no such path " + path +
                          " (allowed: /, /api/state, /api/set, ... as the README lists them)");
  if (found->post ? !post : !get)
    return error(405, r.method + " " + path +
                          " is not allowed (allowed: " + (found->post ? "POST" : "GET") + ")");

  if (path == "/api/state") {
    Json j = Json::parse(control_.state_json());
    {
      std::lock_guard lock(control_mutex_);
      const auto now = std::chrono::steady_clock::now();
      const bool held = lease_held(now);
      if (held && r.client == controller_) controller_seen_ = now;  // the holder is still there
      j["control"] = held ? (r.client == controller_ ? "you" : "another viewer") : "free";
    }
    return json_response(200, j);
  }
  if (path == "/api/scene.toml") {
    HttpResponse out;
    out.content_type = "application/toml; charset=utf-8";
    out.body = control_.scene_toml();
    out.headers.emplace_back("Content-Disposition", "attachment; filename=\"session.toml\"");
    return out;
  }
  if (path == "/api/frame.png" || path == "/api/frame.jpg") {
    HttpResponse out;
    if (path == "/api/frame.png") {
      out.body = control_.frame_png();
      out.content_type = "image/png";
    } else {
      const LiveFrame f = control_.wait_frame(0, 0);
      if (f.jpeg) out.body = *f.jpeg;
      out.content_type = "image/jpeg";
    }
    if (out.body.empty())
      return error(503,
                   "no frame has been drawn yet (allowed: ask again once the "
                   "first frame is drawn)");
    return out;
  }
  if (path == "/api/recordings")
    return json_response(200, Json{{"recordings", control_.recordings()}});

  // State-changing requests: one viewer controls at a time, and only an accepted change
  // takes control (a refused one must not lock the others out).
  std::lock_guard one_change(change_mutex_);
  if (!may_control(r.client))
    return error(409, "another viewer controls this session (it is free again after " +
                          std::to_string(static_cast<int>(kControlLeaseSeconds)) +
                          " s without requests from it)");
  HttpResponse out = answer([&] { return change(r, path); });
  if (out.status >= 200 && out.status < 300) take_control(r.client);
  return out;
}

HttpResponse ApiHandler::change(const HttpRequest& r, const std::string& path) {
  if (path == "/api/control") return json_response(200, Json{{"control", "you"}});
  if (path == "/api/pause") {
    control_.pause();
    return json_response(200, Json{{"paused", true}});
  }
  if (path == "/api/resume") {
    control_.resume();
    return json_response(200, Json{{"paused", false}});
  }
  if (path == "/api/restart") return json_response(200, Json{{"seq", control_.restart()}});
  if (path == "/api/record/start")
    return json_response(200, Json{{"recording", control_.record_start()}});
  if (path == "/api/record/stop") {
    const std::string name = control_.record_stop();
    return json_response(200, Json{{"recorded", name}, {"url", "/recordings/" + name}});
  }
  const Json body = r.body.empty() ? Json::object() : Json::parse(r.body, nullptr, false);
  if (body.is_discarded() || !body.is_object())
    return error(400, "POST " + path + ": the body must be a JSON object, e.g. " +
                          (path == "/api/set" ? "{\"model.noise\": 20}" : "{\"steps\": 100}"));
  if (path == "/api/step") {
    std::int64_t steps = 0;
    if (body.contains("steps")) {
      const Json& s = body["steps"];
      if (!s.is_number_integer() || s.get<std::int64_t>() < 1 ||
          s.get<std::int64_t>() > kMaxStepsPerRequest)
        return error(400, "POST /api/step: steps = " + s.dump() +
                              " is out of range (allowed: an integer 1 <= steps <= " +
                              std::to_string(kMaxStepsPerRequest) + ")");
      steps = s.get<std::int64_t>();
    }
    return json_response(200, Json{{"seq", control_.step(steps)}});
  }
  // /api/set
  if (body.empty()) return error(400, "POST /api/set: no keys given, e.g. {\"model.noise\": 20}");
  std::vector<std::pair<std::string, std::string>> changes;
  for (const auto& [key, value] : body.items()) {
    try {
      changes.emplace_back(key, toml_of(value));
    } catch (const std::invalid_argument& e) {
      return error(400, "POST /api/set " + key + ": " + e.what());
    }
  }
  return json_response(200, Json{{"seq", control_.set(changes)}});
}

}  // namespace floc
