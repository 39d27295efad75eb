// Progress of a stage: a bar with counts and ETA on a terminal, plain lines (every quarter) otherwise, or, for
// wrappers (--progress json), one JSON object per line on stdout:
//   {"event":"progress","stage":"frames","done":3,"total":18,"elapsed":1.25}
//   {"event":"stage","stage":"vote","status":"start"|"done","elapsed":0.84}   (elapsed: seconds since the
//   stage started; for "progress", since the step started)
// tick() and set() may be called from several threads.
#pragma once
#include <chrono>
#include <mutex>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace dm::run {

enum class ProgressMode { Terminal, Quiet, Json };
// Process-wide; set once by the CLI before a run (default Terminal).
void setProgressMode(ProgressMode mode);
ProgressMode progressMode();
// In Json mode: `event` as one line on stdout, flushed. Otherwise nothing.
void progressEvent(const nlohmann::json& event);

class Progress {
 public:
  Progress(std::string stage, std::size_t total, bool quiet = false);
  void tick(std::size_t n = 1);
  void set(std::size_t done, std::size_t total);
  void done();
  ~Progress();

 private:
  std::string stage_;
  std::size_t total_, count_ = 0;
  bool tty_, quiet_, json_, finished_ = false;
  int lastQuarter_ = 0;
  std::chrono::steady_clock::time_point start_, lastDraw_;
  std::mutex mutex_;
  void draw();
};

}  // namespace dm::run
