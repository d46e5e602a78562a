#pragma once
// run.json: what was run, with what, and how it went.

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "scene/scene.h"

namespace floc {

/// A value of run.json: null, a boolean, an integer, a number (written in the shortest form
/// that reads back exactly; a non-finite one as null) or a string.
using RunValue = std::variant<std::nullptr_t, bool, std::int64_t, double, std::string>;
/// run.json's fields in order: (name, value).
using RunFields = std::vector<std::pair<std::string, RunValue>>;

/// Builds run.json: version, git revision, scene file, seed, then `fields` in order, then
/// the resolved scene.
std::string run_json(const Scene& scene, const RunFields& fields);

/// floc's version and git revision.
const char* floc_version();
const char* floc_git_revision();

}  // namespace floc
