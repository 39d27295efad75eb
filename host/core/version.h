// The program's version: the project version from CMakeLists.txt, and `git describe` of the checkout it was
// built from (empty outside a git checkout). --version prints both; run.json records both.
#pragma once
#include <string>

namespace dm {

std::string projectVersion();  // e.g. "0.1.0"
std::string gitDescribe();     // e.g. "0306703-dirty"; "" when not built from a git checkout
std::string fullVersion();     // "0.1.0 (git 0306703-dirty)", or "0.1.0"

}  // namespace dm
