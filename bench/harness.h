// The benchmark harness: each case verifies its GPU output against the reference before anything is timed,
// then times the GPU path (timestamps and wall clock), the reference, and a peer library when there is one.
// Times are medians over repetitions. Ratios matter here, not absolute times: the machine is shared.
#pragma once
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace dm::bench {

struct Timing {
  double gpuNs = 0;   // device time from timestamp queries (0 when unavailable)
  double wallNs = 0;  // host wall time of the call (submit + wait + host reduction)
};

struct Case {
  std::string kernel;                   // e.g. "area_integrate"
  std::string size;                     // e.g. "3840x2160"
  double bytes = 0;                     // bytes the kernel must move (reads + writes), for GB/s
  std::function<std::string()> verify;  // "" when GPU == reference, else what differs
  std::function<Timing()> gpu;
  std::function<double()> reference;  // wall ns
  std::string peerName;               // e.g. "opencv"; empty: no peer
  std::function<double()> peer;       // wall ns
  // Other figures of the case, measured once after the timing (e.g. the coverage of depth_warp and its peer).
  std::function<std::vector<std::pair<std::string, double>>()> figures;
};

struct Row {
  std::string kernel, size, verdict, peerName;
  double bytes = 0, gpuNs = 0, wallNs = 0, refNs = 0, peerNs = 0;
  std::vector<std::pair<std::string, double>> figures;
  double gbps() const { return gpuNs > 0 ? bytes / gpuNs : 0; }  // bytes per ns = GB/s
};

struct Options {
  int reps = 5;
  std::string filter;  // comma-separated substrings of kernel names; empty: every kernel
  // Whether the kernel named `kernel` runs: the filter is empty or one of its parts is in the name.
  // The copy kernel, the roof of the 'of copy' column, runs whenever the kernel table does.
  bool selects(const std::string& kernel) const;
};

double median(std::vector<double> v);

// Wall time of f() in nanoseconds.
template <class F>
double timeNs(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
}
std::vector<Row> runCases(const std::vector<Case>& cases, const Options& options);

}  // namespace dm::bench
