// The HTTP API's checks and routes, called directly (no sockets): token, Host and Origin,
// control, validation of changes exactly as scene keys, malformed bodies.

#include "serve/api.h"

#include <gtest/gtest.h>

#include "fake_control.h"

namespace floc {
namespace {

const std::string kToken = "0123456789abcdef0123456789abcdef";

struct Api : ::testing::Test {
  test::FakeControl control;
  ApiHandler handler{control,
                     kToken,
                     {"127.0.0.1:8080", "localhost:8080", "[::1]:8080"},
                     FLOC_SOURCE_DIR "/assets/serve"};
  HttpResponse call(const std::string& method, const std::string& target,
                    const std::string& body = "", const std::string& client = "page-1") {
    HttpRequest r;
    r.method = method;
    r.target = target;
    r.host = "127.0.0.1:8080";
    r.client = client;
    r.authorization = "Bearer " + kToken;
    r.body = body;
    return handler.handle(r);
  }
};

TEST_F(Api, EveryRequestNeedsTheTokenAndThisServersHostAndOrigin) {
  HttpRequest r;
  r.method = "GET";
  r.target = "/api/state";
  r.host = "127.0.0.1:8080";
  EXPECT_EQ(handler.handle(r).status, 401);  // no token
  r.target = "/api/state?token=" + kToken;
  EXPECT_EQ(handler.handle(r).status, 200);
  r.target = "/api/state?token=" + kToken.substr(0, 31) + "0";
  EXPECT_EQ(handler.handle(r).status, 401);
  r.target = "/?token=" + kToken;  // the page itself too
  r.host = "evil.example:8080";    // DNS rebinding: a foreign name for this address
  const HttpResponse host = handler.handle(r);
  EXPECT_EQ(host.status, 403);
  EXPECT_NE(host.body.find("Host 'evil.example:8080' is not this server"), std::string::npos);
  r.host = "localhost:8080";
  r.origin = "http://evil.example";  // another page in the same browser
  EXPECT_EQ(handler.handle(r).status, 403);
  r.origin = "http://localhost:8080";
  const HttpResponse page = handler.handle(r);
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("<title>floc serve</title>"), std::string::npos);
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  r.target = "/app.js";
  r.authorization = "Bearer " + kToken;
  EXPECT_EQ(handler.handle(r).status, 200);
  int status = 0;
  EXPECT_EQ(handler.refuse(r, &status), "");
}

TEST_F(Api, SetValidatesLikeASceneKeyAndChangesNothingWhenRefused) {
  HttpResponse ok = call("POST", "/api/set", R"({"model.noise": 20, "camera.preset": "top"})");
  EXPECT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(ok.body, R"({"seq":1})");
  EXPECT_EQ(control.scene().sim.model.noise, 20);
  EXPECT_EQ(control.scene().render.camera.elevation, 90);
  const HttpResponse bad = call("POST", "/api/set", R"({"model.noise": -1, "camera.fov": 50})");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(
      bad.body,
      R"j({"error":"POST /api/set model.noise=-1: model.noise = -1 is out of range (allowed: 0 <= noise)"})j");
  EXPECT_EQ(control.scene().sim.model.noise, 20);
  EXPECT_EQ(control.scene().render.camera.fov, 35);
  EXPECT_EQ(call("POST", "/api/set", R"({"model.nois": 1})").status, 400);
  EXPECT_EQ(call("POST", "/api/set", R"({"model.noise": "loud"})").status, 400);
  EXPECT_EQ(call("POST", "/api/set", R"({"model.noise": {"a": 1}})").status, 400);
  EXPECT_EQ(call("POST", "/api/set", R"({"render.palette_color": [1, 0.5, 0]})").status, 200);
  EXPECT_EQ(call("POST", "/api/set", R"({"render.palette_color": [1, "x", 0]})").status, 400);
}

TEST_F(Api, MalformedBodiesUnknownPathsAndWrongMethodsAre4xx) {
  for (const char* body : {"", "{", "[1, 2]", "null", "\"x\"", "{\"a\":", "\xff\xfe", "{}"})
    EXPECT_EQ(call("POST", "/api/set", body).status, 400) << body;
  EXPECT_EQ(call("GET", "/api/nothing").status, 404);
  EXPECT_EQ(call("GET", "/../../etc/passwd").status, 404);
  EXPECT_EQ(call("GET", "/recordings/../../x.mp4").status, 404);
  EXPECT_EQ(call("GET", "/api/set").status, 405);
  EXPECT_EQ(call("POST", "/api/state").status, 405);
  EXPECT_EQ(call("DELETE", "/").status, 405);
  EXPECT_EQ(call("POST", "/api/step", R"({"steps": 0})").status, 400);
  EXPECT_EQ(call("POST", "/api/step", R"({"steps": 2.5})").status, 400);
  EXPECT_EQ(call("POST", "/api/step", R"({"steps": 25})").status, 200);
  EXPECT_EQ(control.stepped(), 25);
}

TEST_F(Api, PauseResumeRecordAndSceneToml) {
  EXPECT_EQ(call("POST", "/api/pause").status, 200);
  EXPECT_TRUE(control.paused());
  EXPECT_NE(call("GET", "/api/state").body.find(R"("control":"you")"), std::string::npos);
  EXPECT_EQ(call("POST", "/api/resume").status, 200);
  EXPECT_FALSE(control.paused());
  EXPECT_EQ(call("POST", "/api/record/stop").status, 409);
  EXPECT_EQ(call("POST", "/api/record/start").status, 200);
  EXPECT_EQ(call("POST", "/api/record/start").status, 409);
  EXPECT_EQ(call("POST", "/api/record/stop").body,
            R"({"recorded":"live-1.mp4","url":"/recordings/live-1.mp4"})");
  const HttpResponse toml = call("GET", "/api/scene.toml");
  EXPECT_EQ(toml.status, 200);
  EXPECT_NE(toml.body.find("[model]"), std::string::npos);
}

TEST_F(Api, OneViewerControlsAtATime) {
  EXPECT_EQ(call("POST", "/api/pause", "", "a").status, 200);
  const HttpResponse other = call("POST", "/api/resume", "", "b");
  EXPECT_EQ(other.status, 409);
  EXPECT_NE(other.body.find("another viewer controls this session"), std::string::npos);
  EXPECT_NE(call("GET", "/api/state", "", "b").body.find("\"control\":\"another viewer\""),
            std::string::npos);
  EXPECT_EQ(call("GET", "/api/state", "", "b").status, 200);  // watching is allowed
  EXPECT_EQ(call("POST", "/api/resume", "", "a").status, 200);
}

TEST_F(Api, ARefusedRequestDoesNotTakeControl) {
  // Each refused change by viewer "a" (a bad body, bad values, a conflict) leaves control
  // free: viewer "b" may steer right after.
  for (const auto& [path, body] :
       std::vector<std::pair<std::string, std::string>>{{"/api/set", "{"},
                                                        {"/api/set", R"({"model.noise": -1})"},
                                                        {"/api/set", R"({"model.nois": 1})"},
                                                        {"/api/step", R"({"steps": 0})"},
                                                        {"/api/record/stop", ""}}) {
    const HttpResponse refused = call("POST", path, body, "a");
    EXPECT_GE(refused.status, 400) << path << " " << body;
    EXPECT_NE(call("GET", "/api/state", "", "b").body.find(R"("control":"free")"),
              std::string::npos)
        << path << " " << body;
  }
  control.make_unavailable("the session failed: non-finite state");
  EXPECT_EQ(call("POST", "/api/pause", "", "a").status, 503);
  EXPECT_NE(call("GET", "/api/state", "", "b").body.find(R"("control":"free")"), std::string::npos);
  // An accepted change does take it.
  EXPECT_EQ(call("POST", "/api/restart", "", "b").status, 200);
  EXPECT_EQ(call("POST", "/api/pause", "", "a").status, 409);
  EXPECT_EQ(call("POST", "/api/pause", "", "b").status, 200);
}

TEST_F(Api, StepsAboveTheMaximumAreRefusedNamingTheRange) {
  EXPECT_EQ(call("POST", "/api/step", R"({"steps": 10000000})").status, 200);
  const HttpResponse over = call("POST", "/api/step", R"({"steps": 10000001})");
  EXPECT_EQ(over.status, 400);
  EXPECT_EQ(
      over.body,
      R"j({"error":"POST /api/step: steps = 10000001 is out of range (allowed: an integer 1 <= steps <= 10000000)"})j");
  EXPECT_EQ(call("POST", "/api/step", R"({"steps": 100000000})").status, 400);
  EXPECT_EQ(control.stepped(), 10000000);
}

TEST_F(Api, AFailedSessionAnswers503WithWhyAndRestarts) {
  control.make_unavailable(
      "the session failed: non-finite state at t = 1 s (allowed now: POST /api/restart)");
  for (const char* path :
       {"/api/set", "/api/pause", "/api/resume", "/api/step", "/api/record/start"}) {
    const HttpResponse r =
        call("POST", path, std::string(path) == "/api/set" ? R"({"model.noise": 1})" : "");
    EXPECT_EQ(r.status, 503) << path;
    EXPECT_NE(r.body.find("non-finite state at t = 1 s (allowed now: POST /api/restart)"),
              std::string::npos)
        << r.body;
  }
  EXPECT_EQ(call("GET", "/api/restart").status, 405);
  const HttpResponse restarted = call("POST", "/api/restart");
  EXPECT_EQ(restarted.status, 200) << restarted.body;
  EXPECT_EQ(control.restarts(), 1);
  EXPECT_EQ(call("POST", "/api/pause").status, 200);
}

TEST(ApiValues, JsonBecomesTheTomlOfASceneValue) {
  EXPECT_EQ(toml_text_of_json("20"), "20");
  EXPECT_EQ(toml_text_of_json("0.1"), "0.1");
  EXPECT_EQ(toml_text_of_json("1e-300"), "1e-300");
  EXPECT_EQ(toml_text_of_json("true"), "true");
  EXPECT_EQ(toml_text_of_json(R"("pal\"ette")"), R"("pal\"ette")");
  EXPECT_EQ(toml_text_of_json(R"("a\nb")"), R"("a\u000ab")");
  EXPECT_EQ(toml_text_of_json("[1, 0.5, 0]"), "[1, 0.5, 0]");
  EXPECT_THROW(toml_text_of_json("null"), std::invalid_argument);
  EXPECT_THROW(toml_text_of_json("{}"), std::invalid_argument);
  EXPECT_EQ(random_token().size(), 32u);
  EXPECT_NE(random_token(), random_token());
}

}  // namespace
}  // namespace floc
