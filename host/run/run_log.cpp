#include "run_log.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>

namespace dm::run {

RunLog::RunLog(const std::filesystem::path& out) {
  std::filesystem::create_directories(out);
  sink_ = std::make_shared<spdlog::sinks::basic_file_sink_mt>((out / "run.log").string(), false);
  spdlog::default_logger()->sinks().push_back(sink_);
}

RunLog::~RunLog() {
  spdlog::default_logger()->flush();
  auto& sinks = spdlog::default_logger()->sinks();
  sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
}

}  // namespace dm::run
