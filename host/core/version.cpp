#include "version.h"

#include "git_version.h"  // generated at build time (host/install/git_version.cmake)

#ifndef DEFECTMAP_VERSION
#error "DEFECTMAP_VERSION is set by host/CMakeLists.txt"
#endif

namespace dm {

std::string projectVersion() { return DEFECTMAP_VERSION; }
std::string gitDescribe() { return DEFECTMAP_GIT_DESCRIBE; }
std::string fullVersion() {
  const std::string git = gitDescribe();
  return git.empty() ? projectVersion() : projectVersion() + " (git " + git + ")";
}

}  // namespace dm
