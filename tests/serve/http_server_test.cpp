// The HTTP server over real sockets on loopback, with a FakeControl behind it (no GL): the
// deadlines (header, body, each WebSocket message), the connection limits (in all and per
// remote address), bounded memory before the token (the header alone, the token at once,
// the read buffer's maximum), the limits stated in the answers, downloads streamed from disk,
// and listening on every address it accepts. Deadlines are shortened to 200 ms; what must
// happen is asserted within generous bounds (20 s), never that something takes long.

#include "serve/http_server.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fake_control.h"
#include "loopback_client.h"
#include "test_scratch.h"

namespace floc {
namespace {

using test::HttpReply;
using test::LoopbackClient;
using test::Seconds;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const std::string kToken = "0123456789abcdef0123456789abcdef";

// A server on 127.0.0.1 (and ::1 where there is IPv6) at a free port, run on a thread of
// its own until the end of the test.
struct Served {
  test::FakeControl control;
  ApiHandler handler{control, kToken, {}, FLOC_SOURCE_DIR "/assets/serve"};
  std::unique_ptr<HttpServer> server;
  std::atomic<bool> stop{false};
  std::thread thread;

  explicit Served(const ServerLimits& limits = {}) {
    server = std::make_unique<HttpServer>(
        handler, control, std::vector<ListenAddress>{{"127.0.0.1", true}, {"::1", false}}, 0,
        limits);
    const std::string p = std::to_string(server->port());
    handler.set_hosts({"127.0.0.1:" + p, "localhost:" + p, "[::1]:" + p});
    thread = std::thread([this] { server->run(stop); });
  }
  ~Served() {
    stop = true;
    thread.join();
  }
  int port() const { return server->port(); }
  std::string host() const { return "127.0.0.1:" + std::to_string(port()); }
  // A GET with the token.
  std::string get(const std::string& path) const {
    return "GET " + path + "?token=" + kToken + " HTTP/1.1\r\nHost: " + host() + "\r\n\r\n";
  }
};

// Retries `attempt` every 100 ms until it holds or `seconds` pass; whether it held.
template <class Attempt>
bool eventually(double seconds, Attempt attempt) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    if (attempt()) return true;
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(100ms);
  }
}

long peak_rss_kib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

ServerLimits short_deadlines() {
  ServerLimits limits;
  limits.header_timeout = limits.body_timeout = limits.write_timeout = 200ms;
  return limits;
}

TEST(HttpServer, SilentAndSlowConnectionsAreClosedAtTheirDeadlines) {
  Served s(short_deadlines());
  LoopbackClient silent(s.port());
  EXPECT_TRUE(silent.closed_within(Seconds(20))) << "a silent connection stayed open";
  // A header that trickles in, a byte every 50 ms, is cut at the header deadline as a whole.
  LoopbackClient slow(s.port());
  bool closed = false;
  const std::string header = "GET /api/state HTTP/1.1\r\nX-Padding: " + std::string(1000, 'x');
  for (std::size_t i = 0; i < header.size() && !closed; ++i) {
    closed = !slow.send(header.substr(i, 1)) || slow.closed_within(Seconds(0.05));
  }
  EXPECT_TRUE(closed || slow.closed_within(Seconds(20)));
  // A body that never comes, after a header with the token.
  LoopbackClient no_body(s.port());
  ASSERT_TRUE(no_body.send("POST /api/set?token=" + kToken + " HTTP/1.1\r\nHost: " + s.host() +
                           "\r\nContent-Length: 100\r\n\r\n{"));
  EXPECT_TRUE(no_body.closed_within(Seconds(20)));
}

TEST(HttpServer, SilentConnectionsFromOneAddressDoNotLockOthersOut) {
  Served s;  // the deadlines as floc serve has them (10 s): the silent ones stay
  std::vector<std::unique_ptr<LoopbackClient>> silent;
  for (int i = 0; i < 80; ++i)
    silent.push_back(std::make_unique<LoopbackClient>(s.port(), "127.0.0.2"));
  const HttpReply r = test::http_request(s.port(), s.get("/api/state"));
  EXPECT_EQ(r.status, 200) << r.head << r.body;
  // All but the per-address limit were refused at once (before the request above was
  // accepted), saying why.
  int refused = 0;
  std::string why;
  for (auto& c : silent) {
    const HttpReply busy = c->read_reply(Seconds(0.05));
    if (busy.status == 503) {
      ++refused;
      why = busy.body;
    }
  }
  EXPECT_EQ(refused, 80 - kMaxConnectionsPerPeer);
  EXPECT_EQ(
      why,
      R"j({"error":"too many connections from 127.0.0.2: 32 open (allowed: 32 from one address, 64 at once)"})j");
}

TEST(HttpServer, SixtyFourSilentConnectionsAreClosedAndOthersGetIn) {
  Served s(short_deadlines());
  std::vector<std::unique_ptr<LoopbackClient>> silent;  // 8 addresses x 8: the global limit
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 8; ++i)
      silent.push_back(
          std::make_unique<LoopbackClient>(s.port(), "127.0.0." + std::to_string(10 + a)));
  HttpReply r;
  EXPECT_TRUE(eventually(20,
                         [&] {
                           r = test::http_request(s.port(), s.get("/api/state"));
                           return r.status == 200;
                         }))
      << r.status << " " << r.body;
  for (auto& c : silent) EXPECT_TRUE(c->closed_within(Seconds(20)));
}

// The upgrade request of a WebSocket viewer, with the token.
std::string upgrade(const Served& s, const std::string& token = kToken) {
  return "GET /ws?token=" + token + " HTTP/1.1\r\nHost: " + s.host() +
         "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n";
}

TEST(HttpServer, AViewerThatDoesNotReadIsDroppedAndItsSlotFreed) {
  ServerLimits limits = short_deadlines();
  limits.header_timeout = 10s;
  limits.max_connections_per_peer = 2;
  Served s(limits);
  s.control.stream_frames(256 * 1024);
  // Two viewers from one address that take the handshake and then read nothing (a small
  // receive buffer fills at the first frames).
  std::vector<std::unique_ptr<LoopbackClient>> viewers;
  for (int i = 0; i < 2; ++i) {
    viewers.push_back(
        std::make_unique<LoopbackClient>(s.port(), "127.0.0.4", "", Seconds(10), 4096));
    ASSERT_TRUE(viewers.back()->send(upgrade(s)));
    const HttpReply switching = viewers.back()->read_reply(Seconds(20), false);
    ASSERT_EQ(switching.status, 101) << switching.head;
  }
  // Both slots of that address come free: two requests from it at once are answered.
  EXPECT_TRUE(eventually(20, [&] {
    LoopbackClient a(s.port(), "127.0.0.4"), b(s.port(), "127.0.0.4");
    a.send(s.get("/api/state"));
    b.send(s.get("/api/state"));
    return a.read_reply().status == 200 && b.read_reply().status == 200;
  }));
  for (auto& v : viewers) EXPECT_TRUE(v->closed_within(Seconds(20)));
}

TEST(HttpServer, TheTokenIsCheckedBeforeAnyBodyIsRead) {
  Served s;
  // The body is announced and never sent: the answer comes from the header alone.
  LoopbackClient c(s.port());
  ASSERT_TRUE(
      c.send("POST /api/set HTTP/1.1\r\nHost: " + s.host() + "\r\nContent-Length: 1000\r\n\r\n"));
  const HttpReply r = c.read_reply(Seconds(20));
  EXPECT_EQ(r.status, 401);
  EXPECT_NE(r.body.find("the token is missing"), std::string::npos) << r.body;
  // Nor is the WebSocket upgrade taken without it; the answer says why.
  LoopbackClient w(s.port());
  ASSERT_TRUE(w.send(upgrade(s, "wrong")));
  const HttpReply refused = w.read_reply(Seconds(20));
  EXPECT_EQ(refused.status, 401);
  EXPECT_NE(refused.body.find("the token is wrong"), std::string::npos) << refused.body;
}

TEST(HttpServer, AHugeChunkExtensionIsRefusedAndTheServerDoesNotGrow) {
  Served s;
  const long before = peak_rss_kib();
  const std::string piece(64 * 1024, 'e');
  for (const bool with_token : {false, true}) {
    LoopbackClient c(s.port());
    ASSERT_TRUE(c.send("POST /api/set" + (with_token ? "?token=" + kToken : std::string()) +
                       " HTTP/1.1\r\nHost: " + s.host() +
                       "\r\nTransfer-Encoding: chunked\r\n\r\n1;ext="));
    std::uint64_t sent = 0;  // up to 256 MiB of one chunk extension, while watching for an answer
    const HttpReply r = c.send_until_reply(piece, 4096, sent);
    if (with_token) {
      EXPECT_EQ(r.status, 413) << r.head;
      EXPECT_NE(r.body.find("does not fit in 81920 bytes"), std::string::npos) << r.body;
    } else {
      EXPECT_EQ(r.status, 401) << r.head;
    }
    EXPECT_LT(sent, 64u << 20) << "the server read on";
  }
  EXPECT_LT(peak_rss_kib() - before, 32 * 1024) << "KiB more at the peak";
}

TEST(HttpServer, TheHeaderAndBodyLimitsAreStatedInTheAnswers) {
  Served s;
  const HttpReply big_header =
      test::http_request(s.port(), "GET /api/state HTTP/1.1\r\nHost: " + s.host() +
                                       "\r\nX-Padding: " + std::string(20000, 'x') + "\r\n\r\n");
  EXPECT_EQ(big_header.status, 431);
  EXPECT_EQ(
      big_header.body,
      R"j({"error":"the request header is larger than 16384 bytes (allowed: up to 16384 bytes)"})j");
  const HttpReply big_body = test::http_request(s.port(), "POST /api/set?token=" + kToken +
                                                              " HTTP/1.1\r\nHost: " + s.host() +
                                                              "\r\nContent-Length: 100000\r\n\r\n");
  EXPECT_EQ(big_body.status, 413);
  EXPECT_EQ(
      big_body.body,
      R"j({"error":"the request body is larger than 65536 bytes (allowed: up to 65536 bytes)"})j");
  const HttpReply garbage = test::http_request(s.port(), "GARBAGE\r\n\r\n");
  EXPECT_EQ(garbage.status, 400);
  EXPECT_EQ(garbage.body.rfind(R"({"error":"malformed HTTP request: )", 0), 0u) << garbage.body;
  EXPECT_NE(garbage.body.find("(allowed: HTTP/1.1)"), std::string::npos) << garbage.body;
  // A body that is announced with Expect: 100-continue is asked for once the token is right.
  LoopbackClient c(s.port());
  const std::string body = R"({"model.noise": 20})";
  ASSERT_TRUE(c.send("POST /api/set?token=" + kToken + " HTTP/1.1\r\nHost: " + s.host() +
                     "\r\nExpect: 100-continue\r\nContent-Length: " + std::to_string(body.size()) +
                     "\r\n\r\n"));
  EXPECT_EQ(c.read_reply(Seconds(20)).status, 100);
  ASSERT_TRUE(c.send(body));
  EXPECT_EQ(c.read_reply(Seconds(20)).status, 200);
}

TEST(HttpServer, DownloadsStreamFromDiskInChunks) {
  const auto dir = test::scratch_dir("serve");
  const auto movie = dir / "big.mp4";
  constexpr std::uint64_t kBytes = 256ull << 20;  // sparse: no disk, but 256 MiB to send
  {
    std::ofstream(movie).put('\0');
    std::filesystem::resize_file(movie, kBytes);
  }
  Served s;
  s.control.add_recording("big.mp4", movie.string());
  const long before = peak_rss_kib();
  LoopbackClient c(s.port());
  ASSERT_TRUE(c.send(s.get("/recordings/big.mp4")));
  const HttpReply r = c.read_reply(Seconds(120), /*keep_body=*/false);
  EXPECT_EQ(r.status, 200) << r.head;
  EXPECT_EQ(r.content_length, kBytes);
  EXPECT_TRUE(r.complete) << r.body_bytes << " of " << kBytes << " bytes";
  EXPECT_NE(r.head.find("Content-Disposition: attachment; filename=\"big.mp4\""),
            std::string::npos);
  // Under AddressSanitizer freed chunks wait in its quarantine (256 MiB), so the peak says
  // nothing there; the GCC suite checks it.
#if defined(__SANITIZE_ADDRESS__)
  constexpr bool kMeasures = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  constexpr bool kMeasures = false;
#else
  constexpr bool kMeasures = true;
#endif
#else
  constexpr bool kMeasures = true;
#endif
  if (kMeasures) {
    EXPECT_LT(peak_rss_kib() - before, 64 * 1024) << "KiB more at the peak";
  }
}

TEST(HttpServer, ListensOnEveryLoopbackAddressItAccepts) {
  Served s;
  const std::vector<std::string> at = s.server->addresses();
  ASSERT_FALSE(at.empty());
  EXPECT_EQ(at.front(), "127.0.0.1");
  EXPECT_EQ(test::http_request(s.port(), s.get("/api/state")).status, 200);
  if (at.size() < 2) GTEST_SKIP() << "no IPv6 loopback here";
  EXPECT_EQ(at[1], "::1");
  const std::string p = std::to_string(s.port());
  const HttpReply v6 = test::http_request(
      s.port(), "GET /api/state?token=" + kToken + " HTTP/1.1\r\nHost: [::1]:" + p + "\r\n\r\n",
      "::1");
  EXPECT_EQ(v6.status, 200) << v6.body;
}

}  // namespace
}  // namespace floc
