#pragma once

namespace ambd::sim {

// The build's `git describe --always --dirty` (the project version outside a git checkout),
// generated at build time by cmake/build_version.cmake: `ambd --version` prints it and every
// simulation report carries it, so a figure can be traced to the code that produced it.
const char* build_version();

}  // namespace ambd::sim
