#include "progress.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace dm::run {

namespace {
std::atomic<ProgressMode> gMode{ProgressMode::Terminal};
std::mutex gStdout;  // JSON lines from several threads never interleave
}  // namespace

void setProgressMode(ProgressMode mode) { gMode = mode; }
ProgressMode progressMode() { return gMode; }

void progressEvent(const nlohmann::json& event) {
  if (gMode != ProgressMode::Json) return;
  const std::string line = event.dump();
  std::lock_guard lock(gStdout);
  std::fprintf(stdout, "%s\n", line.c_str());
  std::fflush(stdout);
}

Progress::Progress(std::string stage, std::size_t total, bool quiet)
    : stage_(std::move(stage)),
      total_(total),
      tty_(::isatty(2)),
      quiet_(quiet || gMode == ProgressMode::Quiet),
      json_(gMode == ProgressMode::Json),
      start_(std::chrono::steady_clock::now()) {}

void Progress::tick(std::size_t n) {
  std::lock_guard lock(mutex_);
  count_ += n;
  draw();
}

void Progress::set(std::size_t done, std::size_t total) {
  std::lock_guard lock(mutex_);
  total_ = total;
  count_ = std::min(done, total);
  draw();
}

void Progress::draw() {
  if (quiet_ || total_ == 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (json_) {
    // At most 4 lines a second, and always the last one.
    if (count_ < total_ && now - lastDraw_ < std::chrono::milliseconds(250)) return;
    lastDraw_ = now;
    progressEvent({{"event", "progress"}, {"stage", stage_}, {"done", count_}, {"total", total_},
                   {"elapsed", std::round(elapsed * 1000) / 1000}});
  } else if (tty_) {
    if (count_ < total_ && now - lastDraw_ < std::chrono::milliseconds(100)) return;
    lastDraw_ = now;
    const int width = 30, filled = static_cast<int>(width * count_ / total_);
    const double eta = count_ > 0 ? elapsed * (total_ - count_) / count_ : 0;
    std::fprintf(stderr, "\r%-10s [%s%s] %zu/%zu  %.0f s, ETA %.0f s   ", stage_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), count_, total_, elapsed, eta);
    std::fflush(stderr);
  } else {
    const int quarter = static_cast<int>(4 * count_ / total_);
    if (quarter > lastQuarter_) {
      lastQuarter_ = quarter;
      std::fprintf(stderr, "%s: %zu/%zu (%.1f s)\n", stage_.c_str(), count_, total_, elapsed);
    }
  }
}

void Progress::done() {
  if (finished_) return;
  finished_ = true;
  if (!quiet_ && !json_ && tty_ && total_ > 0) std::fprintf(stderr, "\n");
}

Progress::~Progress() { done(); }

}  // namespace dm::run
