#include "app/compare_command.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>

#include "pipeline/output.h"
#include "record/image_compare.h"
#include "record/png_writer.h"

namespace floc {

namespace {

namespace fs = std::filesystem;

std::string summary(const ImageDifference& d) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "max %d, rms %.4g, %ld of %ld pixels differ", d.max, d.rms,
                d.differing, d.pixels);
  return buf;
}

// The limits in force: both given, one given (the other unchecked), or none (equal images).
ImageTolerance tolerance(const CompareOptions& o) {
  const bool none = o.max_diff < 0 && o.rms < 0;
  return ImageTolerance{.max = none ? 0 : o.max_diff < 0 ? 255 : o.max_diff,
                        .rms = none ? 0 : o.rms < 0 ? 255 : o.rms};
}

bool within(const ImageDifference& d, const CompareOptions& o) {
  return within_tolerance(d, tolerance(o));
}

std::string allowed(const CompareOptions& o) {
  char buf[96];
  if (o.max_diff < 0 && o.rms < 0) return "allowed: equal images (no --max-diff or --rms given)";
  if (o.rms < 0)
    std::snprintf(buf, sizeof buf, "allowed: max <= %d", o.max_diff);
  else if (o.max_diff < 0)
    std::snprintf(buf, sizeof buf, "allowed: rms <= %g", o.rms);
  else
    std::snprintf(buf, sizeof buf, "allowed: max <= %d, rms <= %g", o.max_diff, o.rms);
  return buf;
}

// Which limit a difference is over, and what is allowed.
std::string failed_because(const ImageDifference& d, const CompareOptions& o) {
  const ImageTolerance t = tolerance(o);
  char buf[128];
  if (d.max > t.max)
    std::snprintf(buf, sizeof buf, "max %d is over the limit; %s", d.max, allowed(o).c_str());
  else
    std::snprintf(buf, sizeof buf, "rms %.4g is over the limit; %s", d.rms, allowed(o).c_str());
  return buf;
}

// Both images, read; images of another size are an error naming both files.
ImageDifference compare_pngs(const std::string& expected, const std::string& actual, Image& a,
                             Image& b) {
  a = read_png(expected);
  b = read_png(actual);
  if (a.width != b.width || a.height != b.height)
    throw ImageError("the images differ in size: " + expected + " (expected) is " +
                     std::to_string(a.width) + "x" + std::to_string(a.height) + ", " + actual +
                     " (actual) is " + std::to_string(b.width) + "x" + std::to_string(b.height));
  return compare_images(a, b);
}

void write_image(const std::string& path, const Image& img) {
  write_png(path, img.width, img.height, img.rgba.data(), false);
}

int compare_files(const std::string& expected, const std::string& actual, const CompareOptions& o) {
  Image a, b;
  ImageDifference d;
  try {
    d = compare_pngs(expected, actual, a, b);
  } catch (const ImageError& e) {
    std::cerr << "floc compare: " << e.what() << "\n";
    return 2;
  }
  const bool ok = within(d, o);
  std::cout << actual << ": " << summary(d)
            << (ok ? ": ok" : ": FAILED (" + failed_because(d, o) + ")") << "\n";
  if (!o.diff.empty()) write_image(o.diff, difference_image(a, b));
  return ok ? 0 : 1;
}

std::set<std::string> png_names(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".png")
      names.insert(e.path().filename().string());
  return names;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

/// `relative` (a path inside the report, '/'-separated) as the src of an <img>: every byte but
/// letters, digits, '-', '.', '_', '~' and '/' percent-encoded, so any file name resolves.
std::string url_path(const std::string& relative) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char c : relative) {
    const auto byte = static_cast<unsigned char>(c);
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       c == '-' || c == '.' || c == '_' || c == '~' || c == '/';
    if (plain) {
      out += c;
    } else {
      out += '%';
      out += kHex[byte >> 4];
      out += kHex[byte & 15];
    }
  }
  return out;
}

int compare_directories(const fs::path& expected, const fs::path& actual, const CompareOptions& o) {
  std::set<std::string> want, have;
  try {
    want = png_names(expected);
    have = png_names(actual);
  } catch (const fs::filesystem_error& e) {
    std::cerr << "floc compare: " << e.what() << "\n";
    return 2;
  }
  const fs::path report = o.report.empty() ? actual / "compare-report" : fs::path(o.report);
  std::error_code ec;
  fs::create_directories(report, ec);
  if (ec) throw OutputError("cannot create " + report.string() + ": " + ec.message());
  struct Row {
    std::string name, status, detail;
    bool failed;
    bool diff;
  };
  std::vector<Row> rows;
  for (const std::string& name : want) {
    if (!have.count(name)) {
      rows.push_back({name, "missing", "no " + (actual / name).string(), true, false});
      continue;
    }
    try {
      Image a, b;
      const ImageDifference d =
          compare_pngs((expected / name).string(), (actual / name).string(), a, b);
      const bool ok = within(d, o);
      if (d.differing > 0)
        write_image((report / ("diff-" + name)).string(), difference_image(a, b));
      rows.push_back({name, ok ? "ok" : "FAILED",
                      summary(d) + (ok ? "" : " (" + failed_because(d, o) + ")"), !ok,
                      d.differing > 0});
    } catch (const ImageError& e) {
      rows.push_back({name, "unreadable", e.what(), true, false});
    }
  }
  for (const std::string& name : have)
    if (!want.count(name))
      rows.push_back({name, "extra",
                      "no expected image " + (expected / name).string() +
                          " (regenerate the goldens to add it)",
                      true, false});
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Row& x, const Row& y) { return x.failed > y.failed; });
  int failures = 0;
  for (const Row& r : rows) {
    failures += r.failed;
    std::cout << r.name << ": " << r.status << ": " << r.detail << "\n";
  }
  // The report: failures first, expected | actual | diff side by side. It holds every image it
  // shows (the expected and actual ones copied into expected/ and actual/), so the folder opens
  // from anywhere: uploaded as a CI artifact, moved, or copied.
  auto copy_in = [&](const fs::path& image, const std::string& folder) {
    const std::string relative = folder + "/" + image.filename().string();
    std::error_code copy_ec;
    fs::create_directories(report / folder, copy_ec);
    if (!copy_ec) {
      fs::copy_file(image, report / relative, fs::copy_options::overwrite_existing, copy_ec);
    }
    if (copy_ec) {
      throw OutputError("cannot copy " + image.string() + " into " + report.string() + ": " +
                        copy_ec.message());
    }
    return url_path(relative);
  };
  std::string html =
      "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>floc compare</title>\n"
      "<style>body{font-family:sans-serif;background:#111;color:#ddd}"
      "td{vertical-align:top;padding:4px}img{max-width:420px;border:1px solid #444}"
      ".FAILED,.missing,.extra,.unreadable{color:#f66;font-weight:bold}.ok{color:#6c6}</style>"
      "</head><body>\n<h1>floc compare: " +
      std::to_string(failures) + " of " + std::to_string(rows.size()) + " failed</h1>\n<p>" +
      html_escape(allowed(o)) + "; expected " + html_escape(expected.string()) + ", actual " +
      html_escape(actual.string()) +
      "</p>\n<table>\n<tr><th>image</th><th>expected</th><th>actual</th><th>diff</th></tr>\n";
  for (const Row& r : rows) {
    html += "<tr><td><b>" + html_escape(r.name) + "</b><br><span class=\"" + r.status + "\">" +
            r.status + "</span><br>" + html_escape(r.detail) + "</td>";
    html += want.count(r.name)
                ? "<td><img src=\"" + copy_in(expected / r.name, "expected") + "\"></td>"
                : "<td></td>";
    html += have.count(r.name) ? "<td><img src=\"" + copy_in(actual / r.name, "actual") + "\"></td>"
                               : "<td></td>";
    html += r.diff ? "<td><img src=\"" + url_path("diff-" + r.name) + "\"></td>" : "<td></td>";
    html += "</tr>\n";
  }
  html += "</table>\n</body></html>\n";
  write_file_atomic((report / "report.html").string(), html);
  std::cout << (report / "report.html").string() << "\n";
  return failures > 0 ? 1 : 0;
}

}  // namespace

int compare_command(const std::string& expected, const std::string& actual,
                    const CompareOptions& o) {
  std::error_code ec;
  for (const std::string& path : {expected, actual})
    if (!fs::exists(path, ec)) {
      std::cerr << "floc compare: " << path << " does not exist (allowed: two PNG files, or two "
                << "directories of them)\n";
      return 2;
    }
  const bool a_dir = fs::is_directory(expected, ec), b_dir = fs::is_directory(actual, ec);
  if (a_dir != b_dir) {
    std::cerr << "floc compare: " << (a_dir ? expected : actual)
              << " is a directory and the other is not (compare two files or two directories)\n";
    return 2;
  }
  if (a_dir) return compare_directories(expected, actual, o);
  return compare_files(expected, actual, o);
}

}  // namespace floc
