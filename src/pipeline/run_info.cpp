#include "pipeline/run_info.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "sim/simd.h"

namespace floc {

const char* floc_version() {
  return FLOC_VERSION;
}
const char* floc_git_revision() {
  return FLOC_GIT_REVISION;
}

std::string json_string(const std::string& s) {
  return nlohmann::json(s).dump();
}

std::string json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v).dump() : "null";
}

std::string run_json(const Scene& scene,
                     const std::vector<std::pair<std::string, std::string>>& fields) {
  nlohmann::ordered_json j;
  j["floc_version"] = floc_version();
  j["git_revision"] = floc_git_revision();
  j["simd"] = simd_target_name(simd_target());  // the kernels used (the same bits on any)
  j["scene_file"] = scene.file;
  j["seed"] = scene.sim.start.seed;
  for (const auto& [name, value] : fields) j[name] = nlohmann::ordered_json::parse(value);
  j["scene"] = nlohmann::ordered_json::parse(resolved_json(scene));  // last: it is long
  return j.dump(2) + "\n";
}

}  // namespace floc
