// Progress of a stage: a bar with counts and ETA on a terminal, plain lines (every quarter) otherwise.
// tick() and set() may be called from several threads.
#pragma once
#include <chrono>
#include <mutex>
#include <string>

namespace dm::run {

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
  bool tty_, quiet_, finished_ = false;
  int lastQuarter_ = 0;
  std::chrono::steady_clock::time_point start_, lastDraw_;
  std::mutex mutex_;
  void draw();
};

}  // namespace dm::run
