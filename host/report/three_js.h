// three.js (npm, pinned by host/report/viewer/package-lock.json, MIT licence kept in its text), built into the
// program so that report.html can carry its 3D view inline and work offline. Empty when the build did not find
// it (setup.sh installs it): the report then says that the 3D view was not built in.
#pragma once
#include <string_view>

namespace dm::report {

std::string_view threeJs();

}  // namespace dm::report
