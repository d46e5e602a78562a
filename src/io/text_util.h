#pragma once
// Small helpers the text trajectory formats share: fast exact number formatting and
// parsing, and a line reader that counts lines.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace floc::text {

/// Appends the shortest text that reads back as exactly `v`.
inline void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

/// Splits on blanks.
inline std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

/// A finite number, exactly as written; false if `s` is not one.
inline bool parse_number(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v);
}

/// A number as written, nan and inf included (per-agent columns keep them); false if `s`
/// is not one.
inline bool parse_value(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

inline bool parse_integer(std::string_view s, std::int64_t& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Lines of a file, with a 1 MiB read buffer.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : buffer_(1 << 20) {
    in_.rdbuf()->pubsetbuf(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    in_.open(path, std::ios::binary);
  }
  bool ok() const { return static_cast<bool>(in_); }
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++line_;
    return true;
  }
  long line() const { return line_; }

 private:
  std::vector<char> buffer_;
  std::ifstream in_;
  long line_ = 0;
};

/// Whether `atoms` lines of at least 12 bytes each (six numbers and their blanks) fit in a
/// file of `file_bytes`: a count no file could hold is refused before anything is allocated.
inline bool atoms_fit(std::int64_t atoms, std::uintmax_t file_bytes) {
  return atoms >= 1 && atoms <= 100000000 &&
         static_cast<std::uintmax_t>(atoms) <= file_bytes / 12 + 1;
}

/// Wraps a finite coordinate into [0, L).
inline double wrap_into(double x, double box) {
  if (x >= 0 && x < box) return x;
  x -= box * std::floor(x / box);
  return x >= 0 && x < box ? x : 0.0;
}

}  // namespace floc::text
