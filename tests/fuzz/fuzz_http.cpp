// libFuzzer target: floc serve's request handling (serve/api.h) behind the sockets. The
// input is a request as it arrives: "METHOD TARGET" on the first line, "Name: value" header
// lines, an empty line, the body. The handler must answer every input with a 2xx-5xx status
// and a JSON body for JSON responses, never throw, and refuse anything without the token
// (401) or from a foreign Host or Origin (403); an accepted change leaves a valid scene.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "serve/api.h"
#include "serve/fake_control.h"  // tests/serve

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  floc::HttpRequest r;
  std::size_t at = input.find('\n');
  const std::string first = input.substr(0, at);
  const std::size_t space = first.find(' ');
  r.method = first.substr(0, space);
  r.target = space == std::string::npos ? "" : first.substr(space + 1);
  while (at != std::string::npos && at + 1 <= input.size()) {
    const std::size_t end = input.find('\n', at + 1);
    const std::string line = input.substr(at + 1, end == std::string::npos ? end : end - at - 1);
    at = end;
    if (line.empty()) {
      r.body = end == std::string::npos ? "" : input.substr(end + 1);
      break;
    }
    const std::size_t colon = line.find(": ");
    if (colon == std::string::npos) continue;
    const std::string name = line.substr(0, colon), value = line.substr(colon + 2);
    if (name == "Host") r.host = value;
    if (name == "Origin") r.origin = value;
    if (name == "Authorization") r.authorization = value;
    if (name == "X-Floc-Client") r.client = value;
  }
  static floc::test::FakeControl control;
  static floc::ApiHandler handler(control, "fuzztoken", {"127.0.0.1:8080", "localhost:8080"},
                                  FLOC_SOURCE_DIR "/assets/serve");
  const floc::HttpResponse out = handler.handle(r);
  if (out.status < 200 || out.status > 599) std::abort();
  if (out.content_type == "application/json" &&
      nlohmann::json::parse(out.body, nullptr, false).is_discarded())
    std::abort();
  const bool token = r.target.find("token=fuzztoken") != std::string::npos ||
                     r.authorization == "Bearer fuzztoken";
  if (out.status < 400 && (!token || (r.host != "127.0.0.1:8080" && r.host != "localhost:8080")))
    std::abort();
  if (out.status == 200 && r.method == "POST") {
    const std::string toml = floc::resolved_toml(control.scene());
    if (floc::resolved_toml(floc::parse_scene(toml, "live.toml")) != toml) std::abort();
  }
  return 0;
}
