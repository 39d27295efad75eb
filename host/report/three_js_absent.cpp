// three.js was not found at build time (host/report/viewer/node_modules: run setup.sh): no 3D view.
#include "report/three_js.h"

namespace dm::report {

std::string_view threeJs() { return {}; }

}  // namespace dm::report
