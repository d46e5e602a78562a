// `floc serve` as a command. Without EGL: bad values of its options exit 2 with one line
// naming the option, what was given and what is allowed, before anything starts; the
// url-file is written for this user only; the addresses listened on and the Host names
// accepted for each --bind. With EGL (GLTest): the real command, its printed URL and
// url-file, for --bind ::1 and for --bind 0.0.0.0 with --host.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "app/cli_util.h"
#include "pipeline/output.h"
#include "loopback_client.h"
#include "serve/addresses.h"
#include "test_scratch.h"

extern char** environ;

namespace floc {
namespace {

namespace fs = std::filesystem;
using test::Seconds;

// floc serve with `args` on the paper's scene: its exit code and output.
test::Result serve(const std::string& args) {
  return test::floc("serve " + test::scene_path("paper-n200.toml") + " " + args);
}

// The message is one line containing `what`; a command-line mistake is followed by the help
// of floc serve, nothing else.
void expect_one_line(const test::Result& r, const std::string& what) {
  const std::string first = r.out.substr(0, r.out.find('\n'));
  EXPECT_NE(first.find(what), std::string::npos) << r.out;
  const std::string rest = r.out.substr(std::min(r.out.size(), first.size() + 1));
  if (!rest.empty()) {
    EXPECT_EQ(rest.find("\nthe scene live in a browser"), 0u) << r.out;
  }
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(ServeCommand, RecordingCapsAreStatedAndBadOnesExit2) {
  const test::Result help = test::floc("serve --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--max-recording-minutes"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("this long (default 60)"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("many MiB (default 2048)"), std::string::npos) << help.out;
  test::Result r = serve("--max-recording-minutes 0");
  EXPECT_EQ(r.code, 2);
  expect_one_line(r, "--max-recording-minutes: got 0 (allowed: a number > 0 of minutes)");
  r = serve("--max-recording-mb -5");
  EXPECT_EQ(r.code, 2);
  expect_one_line(r, "--max-recording-mb: got -5 (allowed: a number > 0 of MiB)");
}

TEST(ServeCommand, BadAddressesDevicesAndHostNamesExit2) {
  test::Result r = serve("--bind 999.1.1.1");
  EXPECT_EQ(r.code, 2);
  expect_one_line(r,
                  "--bind: got 999.1.1.1 (allowed: an IPv4 or IPv6 address, e.g. 127.0.0.1, ::1 "
                  "or 0.0.0.0, or localhost)");
  r = serve("--egl-device gpu");
  EXPECT_EQ(r.code, 2);
  expect_one_line(r,
                  "--egl-device: got 'gpu' (allowed: auto, software, surfaceless, default, none "
                  "or a device index 0, 1, ...)");
  r = serve("--host 'a b'");
  EXPECT_EQ(r.code, 2);
  expect_one_line(r, "--host: got 'a b' (allowed: a host name or address");
}

TEST(ServeCommand, TheUrlFileIsThisUsersOnlyAndReplacedAtomically) {
  const fs::path dir = test::scratch_dir("serve");
  const fs::path url = dir / "url.txt", elsewhere = dir / "elsewhere.txt";
  std::ofstream(elsewhere) << "not to be touched\n";
  fs::create_symlink(elsewhere, url);  // planted where the url-file goes
  const mode_t old_mask = ::umask(0);  // a umask that takes nothing away
  write_private_file_atomic(url.string(), "http://127.0.0.1:8080/?token=secret\n");
  ::umask(old_mask);
  struct stat st {};
  ASSERT_EQ(::lstat(url.c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));  // the link was replaced, not followed
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(test::read_text(url), "http://127.0.0.1:8080/?token=secret\n");
  EXPECT_EQ(test::read_text(elsewhere), "not to be touched\n");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);  // no temporary file left
}

TEST(ServeCommand, ListensOnWhatItAcceptsAndNamesItInTheUrl) {
  const auto loopback = listen_addresses("127.0.0.1");
  ASSERT_EQ(loopback.size(), 2u);
  EXPECT_EQ(loopback[0].address, "127.0.0.1");
  EXPECT_EQ(loopback[1].address, "::1");
  EXPECT_FALSE(loopback[1].required);
  EXPECT_EQ(listen_addresses("localhost")[0].address, "127.0.0.1");
  EXPECT_EQ(listen_addresses("::1").size(), 1u);
  // Only the names of what it listens on: no [::1] without IPv6, no 127.0.0.1 for ::1.
  EXPECT_EQ(accepted_hosts({"127.0.0.1"}, 8080, {}),
            (std::vector<std::string>{"127.0.0.1:8080", "localhost:8080"}));
  EXPECT_EQ(accepted_hosts({"127.0.0.1", "::1"}, 8080, {}),
            (std::vector<std::string>{"127.0.0.1:8080", "localhost:8080", "[::1]:8080"}));
  EXPECT_EQ(accepted_hosts({"::1"}, 8080, {}),
            (std::vector<std::string>{"[::1]:8080", "localhost:8080"}));
  EXPECT_EQ(accepted_hosts({"192.168.1.5"}, 8080, {"Floc.Example"}),
            (std::vector<std::string>{"192.168.1.5:8080", "floc.example:8080", "floc.example"}));
  // Every interface: the machine's addresses and name.
  const auto any = accepted_hosts({"0.0.0.0"}, 8080, {});
  EXPECT_TRUE(contains(any, "127.0.0.1:8080"));
  for (const std::string& a : network_addresses(false))
    EXPECT_TRUE(contains(any, a + ":8080")) << a;
  char name[256] = {};
  ASSERT_EQ(::gethostname(name, sizeof name - 1), 0);
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  EXPECT_TRUE(contains(any, lower + ":8080"));
  EXPECT_EQ(url_authority(url_address("::1"), 8080), "[::1]:8080");
  EXPECT_EQ(url_authority(url_address("0.0.0.0"), 8080), "127.0.0.1:8080");
  EXPECT_EQ(url_authority(url_address("::"), 8080), "[::1]:8080");
  EXPECT_TRUE(is_loopback_bind("127.0.0.1") && is_loopback_bind("::1") &&
              is_loopback_bind("localhost") && is_loopback_bind("127.0.0.5"));
  EXPECT_FALSE(is_loopback_bind("0.0.0.0") || is_loopback_bind("::") ||
               is_loopback_bind("192.168.1.5"));
}

// `floc serve` running in the background, its output in a file; stopped (SIGINT) at the end.
class ServeProcess {
 public:
  ServeProcess(const fs::path& dir, const std::vector<std::string>& args) : log_(dir / "log.txt") {
    std::vector<std::string> argv = {FLOC_EXE,
                                     "serve",
                                     test::scene_path("paper-n200.toml"),
                                     "--set",
                                     "render.width=320",
                                     "--set",
                                     "render.height=180",
                                     "--port",
                                     "0",
                                     "--url-file",
                                     (dir / "url.txt").string(),
                                     "-o",
                                     (dir / "out").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c;
    for (std::string& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, 1, 2);
    const mode_t old_mask = ::umask(022);  // as a shell has it: files 0644 unless made private
    if (posix_spawn(&pid_, FLOC_EXE, &files, nullptr, c.data(), environ) != 0) pid_ = -1;
    ::umask(old_mask);
    posix_spawn_file_actions_destroy(&files);
  }
  ~ServeProcess() { stop(); }
  /// The URL once the url-file is there ("" if it is not within `seconds`).
  std::string url(const fs::path& file, double seconds) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (fs::exists(file)) {
        std::string u = test::read_text(file);
        if (!u.empty() && u.back() == '\n') return u.substr(0, u.size() - 1);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return {};
  }
  /// SIGINT, then its exit code (-1 if it did not end within 30 s: killed then).
  int stop() {
    if (pid_ <= 0) return code_;
    ::kill(pid_, SIGINT);
    int status = 0;
    for (int k = 0; k < 300; ++k) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return code_;
  }
  std::string output() const { return test::read_text(log_); }

 private:
  fs::path log_;
  pid_t pid_ = -1;
  int code_ = -1;
};

// "http://[::1]:4321/?token=T" -> 4321 and T.
void parse_url(const std::string& url, int& port, std::string& token) {
  const std::size_t colon = url.rfind(':', url.find("/?token="));
  port = std::atoi(url.c_str() + colon + 1);
  token = url.substr(url.find("?token=") + 7);
}

std::string state_request(const std::string& host, const std::string& token) {
  return "GET /api/state?token=" + token + " HTTP/1.1\r\nHost: " + host + "\r\n\r\n";
}

TEST(ServeCommandGLTest, BindV6LoopbackPrintsAUrlInBracketsThatConnects) {
  const fs::path dir = test::scratch_dir("serve");
  ServeProcess floc_serve(dir, {"--bind", "::1"});
  const std::string url = floc_serve.url(dir / "url.txt", 120);
  ASSERT_FALSE(url.empty()) << floc_serve.output();
  EXPECT_EQ(url.rfind("http://[::1]:", 0), 0u) << url;
  EXPECT_NE(floc_serve.output().find("serving " + url), std::string::npos);
  struct stat st {};
  ASSERT_EQ(::stat((dir / "url.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);  // the token: this user's only
  int port = 0;
  std::string token;
  parse_url(url, port, token);
  const std::string p = std::to_string(port);
  const test::HttpReply r = test::http_request(port, state_request("[::1]:" + p, token), "::1");
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(test::http_request(port, state_request("localhost:" + p, token), "::1").status, 200);
  // It does not listen on 127.0.0.1, so it does not take that name either.
  EXPECT_EQ(test::http_request(port, state_request("127.0.0.1:" + p, token), "::1").status, 403);
  EXPECT_EQ(floc_serve.stop(), 0) << floc_serve.output();
}

TEST(ServeCommandGLTest, BindAnyAcceptsTheMachinesNamesWarnsAndTakesHost) {
  const fs::path dir = test::scratch_dir("serve");
  ServeProcess floc_serve(dir, {"--bind", "0.0.0.0", "--host", "floc.example"});
  const std::string url = floc_serve.url(dir / "url.txt", 120);
  ASSERT_FALSE(url.empty()) << floc_serve.output();
  const std::string out = floc_serve.output();
  EXPECT_NE(out.find("floc: warning: --bind 0.0.0.0 serves this session beyond this machine "
                     "over plain HTTP: the token crosses the network unencrypted"),
            std::string::npos)
      << out;
  int port = 0;
  std::string token;
  parse_url(url, port, token);
  const std::string p = std::to_string(port);
  // Every request goes to 127.0.0.1; only the name in Host changes.
  for (const std::string& host :
       {"127.0.0.1:" + p, "localhost:" + p, "floc.example:" + p, std::string("floc.example")})
    EXPECT_EQ(test::http_request(port, state_request(host, token)).status, 200) << host;
  for (const std::string& a : network_addresses(false))
    EXPECT_EQ(test::http_request(port, state_request(a + ":" + p, token)).status, 200) << a;
  const test::HttpReply foreign =
      test::http_request(port, state_request("evil.example:" + p, token));
  EXPECT_EQ(foreign.status, 403);
  EXPECT_NE(foreign.body.find("floc.example:" + p), std::string::npos) << foreign.body;
  EXPECT_EQ(floc_serve.stop(), 0) << floc_serve.output();
}

}  // namespace
}  // namespace floc
