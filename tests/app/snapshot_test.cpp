// `floc snapshot` and `floc compare`, the snapshot-test workflow, through the real binary.

#include <gtest/gtest.h>

#include <cctype>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "cli_util.h"
#include "record/png_writer.h"

namespace floc {
namespace {

namespace fs = std::filesystem;
using test::floc;

const std::string kScene = test::scene_path("fig2.toml") + " --set overlay.font_size=9";

TEST(SnapshotGLTest, SameInputsGiveTheSameBytesOnAnyThreadCount) {
  const auto dir = test::scratch("snapshot-threads");
  auto r = floc("snapshot " + kScene + " --at 3 --size 320x240 -o " + (dir / "a.png").string() +
                " --threads 1");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, (dir / "a.png").string() + "\n");
  r = floc("snapshot " + kScene + " --at 3 --size 320x240 -o " + (dir / "b.png").string() +
           " --threads 2");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(test::read_bytes(dir / "a.png") == test::read_bytes(dir / "b.png"));
  r = floc("compare " + (dir / "a.png").string() + " " + (dir / "b.png").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, (dir / "b.png").string() + ": max 0, rms 0, 0 of 76800 pixels differ: ok\n");
  // Another time is another picture.
  r = floc("snapshot " + kScene + " --at 3.2 --size 320x240 -o " + (dir / "c.png").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = floc("compare " + (dir / "a.png").string() + " " + (dir / "c.png").string() + " --diff " +
           (dir / "d.png").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(" is over the limit; allowed: equal images (no --max-diff or --rms given))"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(fs::exists(dir / "d.png"));
  r = floc("compare " + (dir / "a.png").string() + " " + (dir / "c.png").string() +
           " --max-diff 255 --rms 200");
  EXPECT_EQ(r.code, 0) << r.out;
}

TEST(SnapshotGLTest, ShowsItsProgressAsEveryJobDoes) {
  const auto dir = test::scratch("snapshot-progress");
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / "progress.json");
  const auto r = floc("snapshot " + kScene + " --at 2 --size 160x120 -q -o " +
                      (dir / "a.png").string() + " --progress-file " +
                      (dir / "progress.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string text = test::read_text(dir / "progress.json");
  EXPECT_NE(text.find("\"phase\":\"snapshot\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"fraction\":1.0"), std::string::npos) << text;
}

TEST(SnapshotGLTest, AnExistingFileIsReplacedOnlyWithForceAndOnlyPngIsWritten) {
  const auto dir = test::scratch("snapshot-force");
  std::filesystem::create_directories(dir);
  const std::string out = (dir / "a.png").string();
  std::ofstream(out) << "mine";
  auto r = floc("snapshot " + kScene + " --at 1 --size 160x120 -q -o " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "floc: " + out + " exists (allowed: --force to replace it, or another -o)\n");
  EXPECT_EQ(test::read_text(out), "mine");
  r = floc("snapshot " + kScene + " --at 1 --size 160x120 -q --force -o " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(test::read_bytes(out).substr(1, 3), "PNG");
  const std::string jpeg = (dir / "a.jpg").string();
  r = floc("snapshot " + kScene + " --at 1 -q -o " + jpeg);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "floc: -o " + jpeg +
                       ": floc snapshot writes PNG (allowed: a file name ending in .png)\n");
  EXPECT_FALSE(std::filesystem::exists(jpeg));
}

TEST(SnapshotGLTest, AWrongDeviceIndexIsABadValueNotAMissingInstall) {
  const auto dir = test::scratch("snapshot-device");
  std::filesystem::create_directories(dir);
  const auto r = floc("snapshot " + kScene + " --at 1 --size 160x120 -q --egl-device 99 -o " +
                      (dir / "a.png").string());
  if (r.out.find("but there is") == std::string::npos &&
      r.out.find("but there are") == std::string::npos)
    GTEST_SKIP() << "no EGL devices listed here: " << r.out;
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("(allowed: auto, software, surfaceless, default, none or an index below "),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("install"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "a.png"));
}

TEST(SnapshotGLTest, FromATrajectoryIsTheSameFrame) {
  const auto dir = test::scratch("snapshot-from");
  const std::string six = " --set run.duration=6";
  auto r = floc("run " + kScene + six + " -q -o " + (dir / "run").string() +
                " --set output.trajectory=t.h5 --set output.trajectory_every=0.005");
  ASSERT_EQ(r.code, 0) << r.out;
  r = floc("snapshot " + kScene + six + " --at 5 --size 320x240 -o " + (dir / "live.png").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = floc("snapshot --from " + (dir / "run/t.h5").string() + " --set overlay.font_size=9" +
           " --at 5 --size 320x240 -o " + (dir / "file.png").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = floc("compare " + (dir / "live.png").string() + " " + (dir / "file.png").string());
  EXPECT_EQ(r.code, 0) << r.out;
}

// A small RGBA image, every pixel `v`, except pixel 0 set to `v0`.
void write_flat(const fs::path& p, int w, int h, std::uint8_t v, std::uint8_t v0) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w * h * 4), v);
  rgba[0] = v0;
  for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
  write_png(p.string(), w, h, rgba.data(), false);
}

TEST(Compare, FilesToleranceAndErrors) {
  const auto dir = test::scratch("compare-files");
  fs::create_directories(dir);
  write_flat(dir / "a.png", 10, 10, 100, 100);
  write_flat(dir / "b.png", 10, 10, 100, 104);  // one channel of one pixel off by 4
  write_flat(dir / "small.png", 8, 10, 100, 100);
  const std::string a = (dir / "a.png").string(), b = (dir / "b.png").string();
  auto r = floc("compare " + a + " " + b);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, b + ": max 4, rms 0.2, 1 of 100 pixels differ: FAILED (max 4 is over the "
                       "limit; allowed: equal images (no --max-diff or --rms given))\n");
  EXPECT_EQ(floc("compare " + a + " " + b + " --max-diff 4 --rms 0.2").code, 0);
  EXPECT_EQ(floc("compare " + a + " " + b + " --max-diff 3 --rms 1").code, 1);
  // A tolerance given alone is not undone by the other one's default.
  EXPECT_EQ(floc("compare " + a + " " + b + " --max-diff 4").code, 0);
  EXPECT_EQ(floc("compare " + a + " " + b + " --rms 0.2").code, 0);
  r = floc("compare " + a + " " + b + " --rms 0.1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("FAILED (rms 0.2 is over the limit; allowed: rms <= 0.1)"),
            std::string::npos)
      << r.out;
  r = floc("compare " + a + " " + (dir / "small.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "floc compare: the images differ in size: " + a + " (expected) is 10x10, " +
                       (dir / "small.png").string() + " (actual) is 8x10\n");
  r = floc("compare " + a + " " + (dir / "none.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "floc compare: " + (dir / "none.png").string() +
                       " does not exist (allowed: two PNG files, or two directories of them)\n");
  r = floc("compare " + (dir / "goldn").string() + " " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "floc compare: " + (dir / "goldn").string() +
                       " does not exist (allowed: two PNG files, or two directories of them)\n");
  std::ofstream(dir / "text.png") << "not a png";
  r = floc("compare " + a + " " + (dir / "text.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out.rfind("floc compare: " + (dir / "text.png").string() + ": not a readable PNG", 0),
            0u)
      << r.out;
}

TEST(Compare, DirectoriesListMissingAndExtraAndWriteAReport) {
  const auto dir = test::scratch("compare-dirs");
  const fs::path golden = dir / "golden", actual = dir / "actual";
  fs::create_directories(golden);
  fs::create_directories(actual);
  write_flat(golden / "same.png", 6, 6, 50, 50);
  write_flat(actual / "same.png", 6, 6, 50, 50);
  write_flat(golden / "changed.png", 6, 6, 50, 50);
  write_flat(actual / "changed.png", 6, 6, 50, 90);
  write_flat(golden / "gone.png", 6, 6, 50, 50);
  write_flat(actual / "new.png", 6, 6, 50, 50);
  const auto r = floc("compare " + golden.string() + " " + actual.string());
  EXPECT_EQ(r.code, 1);
  // Failures first, each on one line, then the report.
  const fs::path report = actual / "compare-report";
  EXPECT_EQ(r.out,
            "changed.png: FAILED: max 40, rms 3.333, 1 of 36 pixels differ (max 40 is over the "
            "limit; allowed: equal images (no --max-diff or --rms given))\n"
            "gone.png: missing: no " +
                (actual / "gone.png").string() +
                "\n"
                "new.png: extra: no expected image " +
                (golden / "new.png").string() +
                " (regenerate the goldens to add it)\n"
                "same.png: ok: max 0, rms 0, 0 of 36 pixels differ\n" +
                (report / "report.html").string() + "\n");
  const std::string html = test::read_text(report / "report.html");
  EXPECT_NE(html.find("floc compare: 3 of 4 failed"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"diff-changed.png\">"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"expected/changed.png\">"), std::string::npos) << html;
  EXPECT_NE(html.find("<img src=\"actual/changed.png\">"), std::string::npos) << html;
  EXPECT_TRUE(fs::exists(report / "diff-changed.png"));
  EXPECT_LT(html.find("changed.png"), html.find("same.png"));
  // Within tolerance and nothing missing: exit 0.
  fs::remove(golden / "gone.png");
  fs::remove(actual / "new.png");
  EXPECT_EQ(
      floc("compare " + golden.string() + " " + actual.string() + " --max-diff 40 --rms 3.4").code,
      0);
}

/// The src of every <img> in `html`, in order.
std::vector<std::string> image_sources(const std::string& html) {
  std::vector<std::string> sources;
  const std::string open = "<img src=\"";
  for (std::size_t at = html.find(open); at != std::string::npos; at = html.find(open, at)) {
    at += open.size();
    const std::size_t end = html.find('"', at);
    if (end == std::string::npos) break;
    sources.push_back(html.substr(at, end - at));
  }
  return sources;
}

/// `src` with its %XX escapes decoded ("" if one is malformed).
std::string percent_decoded(const std::string& src) {
  std::string out;
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (src[i] != '%') {
      out += src[i];
      continue;
    }
    if (i + 2 >= src.size() || !std::isxdigit(static_cast<unsigned char>(src[i + 1])) ||
        !std::isxdigit(static_cast<unsigned char>(src[i + 2]))) {
      return "";
    }
    out += static_cast<char>(std::stoi(src.substr(i + 1, 2), nullptr, 16));
    i += 2;
  }
  return out;
}

TEST(Compare, TheReportFolderHoldsEveryImageItShows) {
  // A CI job uploads only the report folder: it must show every image from wherever it lands,
  // with the expected and actual folders gone.
  const auto dir = test::scratch("compare-report-anywhere");
  const fs::path golden = dir / "golden", actual = dir / "actual", report = dir / "report";
  fs::create_directories(golden);
  fs::create_directories(actual);
  write_flat(golden / "same.png", 6, 6, 50, 50);
  write_flat(actual / "same.png", 6, 6, 50, 50);
  write_flat(golden / "changed.png", 6, 6, 50, 50);
  write_flat(actual / "changed.png", 6, 6, 50, 90);
  write_flat(golden / "gone.png", 6, 6, 60, 60);
  write_flat(actual / "new.png", 6, 6, 70, 70);
  write_flat(golden / "two words #1%.png", 6, 6, 80, 80);  // needs escaping in a URL
  write_flat(actual / "two words #1%.png", 6, 6, 80, 20);
  const auto r =
      floc("compare " + golden.string() + " " + actual.string() + " --report " + report.string());
  EXPECT_EQ(r.code, 1) << r.out;
  // What each image in the report must be: the file it was copied from.
  std::map<std::string, std::string> originals;  // bytes of the sources, by name in the report
  for (const fs::path& folder : {golden, actual}) {
    for (const auto& e : fs::directory_iterator(folder)) {
      const std::string copy =
          (folder == golden ? "expected/" : "actual/") + e.path().filename().string();
      originals[copy] = test::read_bytes(e.path());
    }
  }

  const fs::path uploaded = dir / "elsewhere" / "artifact";
  fs::create_directories(uploaded.parent_path());
  fs::copy(report, uploaded, fs::copy_options::recursive);
  fs::remove_all(golden);
  fs::remove_all(actual);
  fs::remove_all(report);

  const std::string html = test::read_text(uploaded / "report.html");
  const std::vector<std::string> sources = image_sources(html);
  // expected, actual and diff of changed.png and "two words #1%.png"; expected and actual of
  // same.png; the one side of gone.png and new.png.
  EXPECT_EQ(sources.size(), 3u + 3u + 2u + 1u + 1u) << html;
  const fs::path root = fs::weakly_canonical(uploaded);
  std::set<std::string> shown;
  for (const std::string& src : sources) {
    const std::string path = percent_decoded(src);
    ASSERT_FALSE(path.empty()) << "malformed src " << src;
    EXPECT_EQ(path.find(':'), std::string::npos) << src << " is not a relative path";
    ASSERT_TRUE(fs::path(path).is_relative()) << src;
    const fs::path file = fs::weakly_canonical(uploaded / path);
    const fs::path inside = file.lexically_relative(root);
    EXPECT_FALSE(inside.empty() || *inside.begin() == "..")
        << src << " resolves outside the report folder: " << file;
    EXPECT_TRUE(fs::is_regular_file(file)) << src << " is not in the report folder";
    if (auto original = originals.find(path); original != originals.end()) {
      EXPECT_TRUE(test::read_bytes(file) == original->second) << src << " is another image";
    } else {
      EXPECT_EQ(path.rfind("diff-", 0), 0u) << src << " is neither a copy nor a diff image";
    }
    shown.insert(path);
  }
  for (const auto& [name, bytes] : originals) {
    EXPECT_TRUE(shown.count(name)) << name << " is not shown";
  }
}

}  // namespace
}  // namespace floc
