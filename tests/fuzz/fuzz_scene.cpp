// libFuzzer target: the scene loader. The input is a scene file's text; lines starting with
// "--set " after it are --set overrides. The loader must accept the scene or refuse it with
// a SceneError of one line; anything else (another exception, a crash, a leak, a hang) is a
// finding. Built by the fuzz preset (scripts/fuzz).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string text;
  std::vector<std::string> sets;
  std::size_t at = 0;
  while (at < input.size()) {
    std::size_t end = input.find('\n', at);
    if (end == std::string::npos) end = input.size();
    const std::string line = input.substr(at, end - at);
    if (line.rfind("--set ", 0) == 0)
      sets.push_back(line.substr(6));
    else
      text += line + "\n";
    at = end + 1;
  }
  try {
    const floc::Scene scene = floc::parse_scene(text, "fuzz.toml", sets);
    floc::check_fits_in_memory(scene, true);
    // What is accepted prints as TOML that reads back to the same scene.
    const std::string toml = floc::resolved_toml(scene);
    if (floc::resolved_toml(floc::parse_scene(toml, "resolved.toml")) != toml) std::abort();
  } catch (const floc::SceneError& e) {
    const std::string what = e.what();
    if (what.empty() || what.find('\n') != std::string::npos) std::abort();
  }
  return 0;
}
