// What made this binary: the project's version, the git commit of its sources and whether their
// tree had uncommitted changes. Every output that says what made it reads these.
#pragma once

#include <string>

namespace boomsim {

struct BuildInfo {
  const char* version;  // CMake's project(VERSION)
  const char* commit;   // 12 hex digits, or "unknown" outside a git checkout
  bool tree_clean;      // false: the build had tracked files that differ from the commit
};

const BuildInfo& build_info();

// "0.1.0 (0123456789ab)", or "0.1.0 (0123456789ab, modified)".
std::string build_text();

}  // namespace boomsim
