// Benchmark cases, one file per kernel. Each factory builds its inputs once (seeded) and returns the cases.
#pragma once
#include <vector>

#include "harness.h"

namespace dm::engine {
class Context;
}

namespace dm::bench {

std::vector<Case> copyCases(engine::Context& ctx);
std::vector<Case> areaIntegrateCases(engine::Context& ctx);
std::vector<Case> scaleCases(engine::Context& ctx);  // depth_warp, scale_map

}  // namespace dm::bench
