// floc serve end to end over real sockets (Boost.Beast client): a LiveSession on llvmpipe
// and the HttpServer on a free port. WebSocket frames, token/Host checks on the upgrade,
// malformed and oversized requests, 20 viewers coming and going, a recording, and the
// session replayed by `floc run` from GET /api/scene.toml to the same bits; the PNG frame
// made in memory, steps carried over frame by frame, a failed session and its restart.

#include <gtest/gtest.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "record/mp4_encoder.h"
#include "serve/api.h"
#include "serve/http_server.h"
#include "serve/live_session.h"

namespace floc {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Reply {
  int status = 0;
  std::string body;
};

class ServeGLTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // A directory per process: ctest runs each test in a process of its own, in parallel.
    dir_ = new std::filesystem::path(test::scratch("serve-" + std::to_string(::getpid())));
    std::filesystem::create_directories(*dir_);
    set_ffmpeg_log_verbose(false);
    scene_ = new Scene(load_scene(FLOC_SOURCE_DIR "/scenes/paper-n200.toml",
                                  {"render.width=640", "render.height=360"}));
    session_ = new LiveSession(*scene_, "", dir_->string());
    session_->start();
    session_->wait_frame(0, 10000);  // the first frame is drawn
    handler_ = new ApiHandler(*session_, "t0k3n", {}, FLOC_SOURCE_DIR "/assets/serve");
    server_ = new HttpServer(*handler_, *session_, "127.0.0.1", 0);
    port_ = server_->port();
    handler_->set_hosts({"127.0.0.1:" + std::to_string(port_)});
    thread_ = new std::thread([] { server_->run(stop_); });
  }
  static void TearDownTestSuite() {
    stop_ = true;
    thread_->join();
    session_->stop();
    delete thread_;
    delete server_;
    delete handler_;
    delete session_;
    delete scene_;
    delete dir_;
  }

  static std::string host() { return "127.0.0.1:" + std::to_string(port_); }

  static Reply request(http::verb verb, const std::string& target, const std::string& body = "",
                       const std::string& origin = "") {
    asio::io_context io;
    tcp::socket s(io);
    s.connect(
        tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
    http::request<http::string_body> req{verb, target, 11};
    req.set(http::field::host, host());
    req.set("X-Floc-Client", "test");
    if (!origin.empty()) req.set(http::field::origin, origin);
    req.body() = body;
    req.prepare_payload();
    http::write(s, req);
    beast::flat_buffer buf;
    http::response<http::string_body> res;
    http::read(s, buf, res);
    return {static_cast<int>(res.result_int()), res.body()};
  }
  static Reply get(const std::string& path) {
    return request(http::verb::get, path + "?token=t0k3n");
  }
  static Reply post(const std::string& path, const std::string& body = "") {
    return request(http::verb::post, path + "?token=t0k3n", body);
  }
  // Raw bytes in, the status line's code out (0 if the server closed without a reply).
  static int raw(const std::string& bytes) {
    asio::io_context io;
    tcp::socket s(io);
    s.connect(
        tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
    asio::write(s, asio::buffer(bytes));
    beast::flat_buffer buf;
    http::response<http::string_body> res;
    beast::error_code ec;
    http::read(s, buf, res, ec);
    return ec ? 0 : static_cast<int>(res.result_int());
  }

  static inline std::filesystem::path* dir_;
  static inline Scene* scene_;
  static inline LiveSession* session_;
  static inline ApiHandler* handler_;
  static inline HttpServer* server_;
  static inline std::thread* thread_;
  static inline std::atomic<bool> stop_{false};
  static inline int port_ = 0;
};

struct Viewer {
  asio::io_context io;
  websocket::stream<tcp::socket> ws{io};
  explicit Viewer(int port, const std::string& target = "/ws?token=t0k3n") {
    ws.next_layer().connect(
        tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    ws.handshake("127.0.0.1:" + std::to_string(port), target);
  }
  // The next frame: its JSON line and JPEG.
  std::pair<Json, std::string> frame() {
    beast::flat_buffer a, b;
    ws.read(a);
    ws.read(b);
    return {Json::parse(beast::buffers_to_string(a.data())), beast::buffers_to_string(b.data())};
  }
};

TEST_F(ServeGLTest, StreamsJpegFramesThatChangeAndAChangeShowsWithinAFewFrames) {
  Viewer v(port_);
  auto [m1, jpeg1] = v.frame();
  auto [m2, jpeg2] = v.frame();
  ASSERT_GE(jpeg1.size(), 1000u);
  EXPECT_EQ(static_cast<unsigned char>(jpeg1[0]), 0xFF);
  EXPECT_EQ(static_cast<unsigned char>(jpeg1[1]), 0xD8);
  EXPECT_GT(m2["frame"].get<int>(), m1["frame"].get<int>());
  EXPECT_GT(m2["t"].get<double>(), m1["t"].get<double>());
  EXPECT_NE(jpeg1, jpeg2);
  const auto sent = Clock::now();
  const Reply r = post("/api/set", R"({"camera.azimuth": 120})");
  ASSERT_EQ(r.status, 200) << r.body;
  const auto seq = Json::parse(r.body)["seq"].get<std::uint64_t>();
  double latency = -1;
  for (int k = 0; k < 60 && latency < 0; ++k) {
    auto [m, jpeg] = v.frame();
    if (m["seq"].get<std::uint64_t>() >= seq)
      latency = std::chrono::duration<double>(Clock::now() - sent).count();
  }
  ASSERT_GE(latency, 0) << "no frame showed the change";
  std::printf("[ latency ] POST /api/set to the first frame showing it: %.0f ms\n", latency * 1e3);
}

TEST_F(ServeGLTest, RefusesUpgradesAndRequestsWithoutTokenOrFromForeignPages) {
  EXPECT_THROW(Viewer(port_, "/ws"), beast::system_error);
  EXPECT_THROW(Viewer(port_, "/ws?token=wrong"), beast::system_error);
  EXPECT_EQ(request(http::verb::get, "/api/state").status, 401);
  EXPECT_EQ(request(http::verb::post, "/api/pause?token=t0k3n", "", "http://evil.example").status,
            403);
  EXPECT_EQ(raw("GET /api/state?token=t0k3n HTTP/1.1\r\nHost: evil.example\r\n\r\n"), 403);
}

TEST_F(ServeGLTest, MalformedAndOversizedRequestsGet4xxAndTheServerGoesOn) {
  EXPECT_EQ(raw("GARBAGE\r\n\r\n"), 400);
  EXPECT_EQ(raw("GET / HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n"), 400);
  EXPECT_EQ(raw("POST /api/set?token=t0k3n HTTP/1.1\r\nHost: " + host() +
                "\r\nContent-Length: 100000\r\n\r\n"),
            413);
  EXPECT_EQ(post("/api/set", "{not json").status, 400);
  EXPECT_EQ(get("/api/nowhere").status, 404);
  EXPECT_EQ(get("/api/state").status, 200);
}

TEST_F(ServeGLTest, TwentyViewersComingAndGoingInALoop) {
  for (int round = 0; round < 5; ++round) {
    std::vector<std::unique_ptr<Viewer>> viewers;
    for (int i = 0; i < 20; ++i) viewers.push_back(std::make_unique<Viewer>(port_));
    for (int i = 0; i < 20; i += 3) viewers[static_cast<std::size_t>(i)]->frame();
    // Half leave without a close handshake, half with one.
    for (int i = 0; i < 20; i += 2) {
      beast::error_code ec;
      viewers[static_cast<std::size_t>(i)]->ws.close(websocket::close_code::normal, ec);
    }
  }
  const Reply r = get("/api/state");
  EXPECT_EQ(r.status, 200);
  Viewer still(port_);
  EXPECT_GE(still.frame().second.size(), 1000u);
}

TEST_F(ServeGLTest, RecordsAnMp4OfWhatIsShown) {
  ASSERT_EQ(post("/api/record/start").status, 200);
  EXPECT_EQ(post("/api/record/start").status, 409);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const Reply stop = post("/api/record/stop");
  ASSERT_EQ(stop.status, 200) << stop.body;
  const std::string url = Json::parse(stop.body)["url"];
  const Reply movie = get(url);
  ASSERT_EQ(movie.status, 200);
  const auto path = *dir_ / "download.mp4";
  std::ofstream(path, std::ios::binary) << movie.body;
  const int frames = test::movie_frames(path);
  std::printf("[ record  ] %d frames in about 2 s\n", frames);
  EXPECT_GE(frames, 2);  // a playable movie of what was shown (about 30 frames/s when idle)
  EXPECT_NE(get("/api/recordings").body.find("live-1.mp4"), std::string::npos);
}

TEST_F(ServeGLTest, TheSessionReplaysAsASceneToTheSameBits) {
  ASSERT_EQ(post("/api/resume").status, 200);
  ASSERT_EQ(post("/api/set", R"({"model.noise": 40, "model.delay": 0.02})").status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ASSERT_EQ(post("/api/set", R"({"model.cutoff": 6, "run.speed": 20})").status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ASSERT_EQ(post("/api/pause").status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(post("/api/step", R"({"steps": 7})").status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const Json state = Json::parse(get("/api/state").body);
  const Reply scene = get("/api/scene.toml");
  ASSERT_EQ(scene.status, 200);
  EXPECT_NE(scene.body.find("\"model.noise\" = 40"), std::string::npos) << scene.body;
  const auto file = *dir_ / "session.toml";
  std::ofstream(file) << scene.body;
  const auto out = *dir_ / "replay";
  const auto r = test::floc("run " + file.string() + " -q -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const Json run = Json::parse(test::read_text(out / "run.json"));
  EXPECT_EQ(run["steps"].get<std::int64_t>(), state["step"].get<std::int64_t>());
  EXPECT_EQ(run["final_state_fingerprint"].get<std::string>(),
            state["state_fingerprint"].get<std::string>());
  EXPECT_EQ(post("/api/resume").status, 200);
}

TEST_F(ServeGLTest, ANewAgentCountStartsAfreshAndTheFrameIsAPng) {
  const Reply png = get("/api/frame.png");
  ASSERT_EQ(png.status, 200);
  EXPECT_EQ(png.body.substr(1, 3), "PNG");
  ASSERT_EQ(post("/api/set", R"({"model.agents": 120})").status, 200);
  Json state;
  for (int k = 0; k < 50; ++k) {
    state = Json::parse(get("/api/state").body);
    if (state["N"] == 120) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(state["N"].get<int>(), 120);
  EXPECT_EQ(state["events"].get<int>(), 0);  // the replay starts at the new start
  EXPECT_LT(state["t"].get<double>(), 60.0);
  const std::string scene = get("/api/scene.toml").body;
  EXPECT_NE(scene.find("agents = 120"), std::string::npos);
  EXPECT_EQ(state["allowed"]["model.noise"].get<std::string>(), "0 <= noise");
  ASSERT_EQ(post("/api/set", R"({"model.agents": 200})").status, 200);
  EXPECT_EQ(post("/api/set", R"({"model.agents": 0})").status, 400);
  EXPECT_EQ(post("/api/set", R"({"integrator.dt": 0.002})").status, 400);
}

TEST_F(ServeGLTest, ReportsFramesPerSecondAndTheLiveKeys) {
  Viewer v(port_);
  const auto start = Clock::now();
  int frames = 0;
  while (std::chrono::duration<double>(Clock::now() - start).count() < 2) {
    v.frame();
    ++frames;
  }
  std::printf("[ frames  ] a viewer received %.1f frames/s at 640x360\n", frames / 2.0);
  EXPECT_GE(frames, 2);  // frames keep coming (the rate is reported, not asserted)
  const Json state = Json::parse(get("/api/state").body);
  EXPECT_GT(state["frames_per_second"].get<double>(), 1);
  EXPECT_TRUE(state["keys"].contains("model.noise"));
  EXPECT_TRUE(state["keys"].contains("camera.azimuth"));
  EXPECT_EQ(state["N"].get<int>(), 200);
}

// Polls `test` every 50 ms until it holds or `seconds` pass; whether it held.
template <class Test>
bool eventually(double seconds, Test test) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    if (test()) return true;
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

TEST_F(ServeGLTest, TheFramePngIsEncodedInMemoryWithNoTemporaryFile) {
  // Where a temporary file would go is not a directory: a PNG that passed through a file
  // there could not be served.
  const auto not_a_directory = *dir_ / "not-a-directory";
  std::ofstream(not_a_directory) << "a file\n";
  const char* tmpdir = std::getenv("TMPDIR");
  const std::string saved = tmpdir ? tmpdir : "";
  ::setenv("TMPDIR", not_a_directory.c_str(), 1);
  const Reply png = get("/api/frame.png");
  if (tmpdir)
    ::setenv("TMPDIR", saved.c_str(), 1);
  else
    ::unsetenv("TMPDIR");
  ASSERT_EQ(png.status, 200) << png.body;
  ASSERT_GE(png.body.size(), 24u);
  EXPECT_EQ(png.body.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(png.body[at])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(png.body[at + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(png.body[at + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(png.body[at + 3]));
  };
  EXPECT_EQ(be32(16), 640u);  // IHDR: the frame at full resolution
  EXPECT_EQ(be32(20), 360u);
}

TEST_F(ServeGLTest, StepsBeyondOneFramesBudgetCarryOverUntilAllAreTaken) {
  ASSERT_EQ(post("/api/pause").status, 200);
  Json state;
  ASSERT_TRUE(eventually(20, [&] {
    state = Json::parse(get("/api/state").body);
    return state["paused"].get<bool>();
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  state = Json::parse(get("/api/state").body);
  const auto before = state["step"].get<std::int64_t>();
  // Many frames' worth: each frame steps for at most 30 ms (N = 200 takes microseconds a step).
  constexpr std::int64_t kSteps = 300000;
  const Reply r = post("/api/step", "{\"steps\": " + std::to_string(kSteps) + "}");
  ASSERT_EQ(r.status, 200) << r.body;
  const auto seq = Json::parse(r.body)["seq"].get<std::uint64_t>();
  Viewer v(port_);
  Json meta;
  ASSERT_TRUE(eventually(300, [&] {
    meta = v.frame().first;
    return meta["seq"].get<std::uint64_t>() >= seq;
  })) << "no frame showed the steps";
  EXPECT_EQ(meta["step"].get<std::int64_t>(), before + kSteps);  // all of them, none dropped
  state = Json::parse(get("/api/state").body);
  EXPECT_EQ(state["step"].get<std::int64_t>(), before + kSteps);
  EXPECT_EQ(state["steps_pending"].get<std::int64_t>(), 0);
  EXPECT_EQ(post("/api/resume").status, 200);
}

TEST_F(ServeGLTest, AFailedSessionSaysWhyRefusesChangesAndRestarts) {
  ASSERT_EQ(post("/api/resume").status, 200);
  ASSERT_EQ(post("/api/record/start").status, 200);
  {
    Viewer v(port_);  // a few frames in the movie
    for (int k = 0; k < 5; ++k) v.frame();
  }
  const Json before = Json::parse(get("/api/state").body);
  // Accepted as scene values, and the state becomes non-finite at once.
  const Reply r =
      post("/api/set", R"({"model.speed": 1e100, "model.noise": 1e100, "model.repulsion": 1e100})");
  ASSERT_EQ(r.status, 200) << r.body;
  Json state;
  ASSERT_TRUE(eventually(60, [&] {
    state = Json::parse(get("/api/state").body);
    return state["failed"].get<bool>();
  })) << state.dump();
  const std::string why = state["failure"].get<std::string>();
  EXPECT_NE(why.find("non-finite"), std::string::npos) << why;
  EXPECT_EQ(state["recording"].get<std::string>(), "");  // finished at the failure, listed
  EXPECT_EQ(state["recordings"].size(), before["recordings"].size() + 1);
  const Reply refused = post("/api/set", R"({"model.noise": 1})");
  EXPECT_EQ(refused.status, 503);
  EXPECT_NE(refused.body.find(why), std::string::npos) << refused.body;
  EXPECT_NE(refused.body.find("POST /api/restart"), std::string::npos) << refused.body;
  EXPECT_EQ(post("/api/pause").status, 503);
  EXPECT_EQ(post("/api/step", "{}").status, 503);
  const auto asked = Clock::now();
  EXPECT_EQ(post("/api/record/stop").status, 503);  // at once, not after a wait
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - asked).count(), 10);

  const Reply restarted = post("/api/restart");
  ASSERT_EQ(restarted.status, 200) << restarted.body;
  const auto seq = Json::parse(restarted.body)["seq"].get<std::uint64_t>();
  Viewer v(port_);
  ASSERT_TRUE(eventually(60, [&] { return v.frame().first["seq"].get<std::uint64_t>() >= seq; }));
  state = Json::parse(get("/api/state").body);
  EXPECT_FALSE(state["failed"].get<bool>());
  EXPECT_EQ(state["failure"].get<std::string>(), "");
  EXPECT_EQ(state["keys"]["model.speed"].get<double>(),
            scene_->sim.model.speed);  // the scene again
  EXPECT_EQ(state["events"].get<int>(), 0);
  EXPECT_EQ(post("/api/set", R"({"model.noise": 30})").status, 200);
}

}  // namespace
}  // namespace floc
