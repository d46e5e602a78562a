#pragma once
// Where floc's data (shaders/, assets/) is found, so that an installed floc runs anywhere.

#include <string>

namespace floc {

/// The folder `name` ("shaders", "assets"): the environment variable `env` if set; else
/// <the executable's folder>/../share/floc/<name> if it exists (an installed floc, see
/// `cmake --install`); else `built_in`, the source tree's folder (a build tree's floc).
std::string data_directory(const char* name, const char* env, const char* built_in);

}  // namespace floc
