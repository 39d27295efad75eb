// A fingerprint of the engine's kernels: a hash of every embedded SPIR-V module. Anything that keys a
// measurement of the kernels (the auto device probe's cache) includes it, so a changed kernel is measured
// again rather than judged by an older one's figures.
#pragma once
#include <string>

namespace dm::engine {

// 16 hex digits (64-bit FNV-1a over the modules, in a fixed order).
std::string kernelsFingerprint();

}  // namespace dm::engine
