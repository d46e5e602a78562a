#include "app/run_info.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "app/output.h"

namespace floc {

const char* floc_version() {
  return FLOC_VERSION;
}
const char* floc_git_revision() {
  return FLOC_GIT_REVISION;
}

std::string json_string(const std::string& s) {
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) about "literal" + std::string.
  std::string out = "\"";
  out += json_escape(s);
  out += '"';
  return out;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string run_json(const Scene& scene,
                     const std::vector<std::pair<std::string, std::string>>& fields) {
  std::ostringstream s;
  s << "{\n  \"floc_version\": " << json_string(floc_version())
    << ",\n  \"git_revision\": " << json_string(floc_git_revision())
    << ",\n  \"scene_file\": " << json_string(scene.file)
    << ",\n  \"seed\": " << scene.sim.start.seed;
  for (const auto& [name, value] : fields) s << ",\n  " << json_string(name) << ": " << value;
  // The resolved scene last: it is long.
  std::string resolved = resolved_json(scene);
  std::string indented;
  for (char c : resolved) {
    indented += c;
    if (c == '\n') indented += "  ";
  }
  s << ",\n  \"scene\": " << indented << "\n}\n";
  return s.str();
}

}  // namespace floc
