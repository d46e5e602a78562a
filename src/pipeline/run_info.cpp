#include "pipeline/run_info.h"

#include <cmath>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "sim/simd.h"

namespace floc {

const char* floc_version() {
  return FLOC_VERSION;
}
const char* floc_git_revision() {
  return FLOC_GIT_REVISION;
}

namespace {

nlohmann::ordered_json json_of(const RunValue& value) {
  return std::visit(
      [](const auto& v) -> nlohmann::ordered_json {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>)
          return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
        else
          return v;
      },
      value);
}

}  // namespace

std::string run_json(const Scene& scene, const RunFields& fields) {
  nlohmann::ordered_json j;
  j["floc_version"] = floc_version();
  j["git_revision"] = floc_git_revision();
  j["simd"] = simd_target_name(simd_target());  // the kernels used (the same bits on any)
  j["scene_file"] = scene.file;
  j["seed"] = scene.sim.start.seed;
  for (const auto& [name, value] : fields) j[name] = json_of(value);
  j["scene"] = nlohmann::ordered_json::parse(resolved_json(scene));  // last: it is long
  return j.dump(2) + "\n";
}

}  // namespace floc
