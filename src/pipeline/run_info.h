#pragma once
// run.json: what was run, with what, and how it went.

#include <string>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace floc {

/// Builds run.json: version, git revision, scene file, the resolved scene, then `fields`
/// (name, raw JSON value) in order.
std::string run_json(const Scene& scene,
                     const std::vector<std::pair<std::string, std::string>>& fields);

/// A JSON string literal.
std::string json_string(const std::string& s);
/// A JSON number (the shortest form that reads back exactly; non-finite values become null).
std::string json_number(double v);

/// floc's version and git revision.
const char* floc_version();
const char* floc_git_revision();

}  // namespace floc
