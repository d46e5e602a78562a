#pragma once

namespace floc {

/// The `floc` command line: subcommands run, render, scene, keys. Returns the exit code.
int floc_main(int argc, char** argv);

}  // namespace floc
