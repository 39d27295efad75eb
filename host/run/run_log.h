// run.log in the run folder: every log line of the run (info, or debug with -v), whatever the terminal shows.
// The file sink is added for the object's lifetime (the CLI's run, or one defectmap.run() from Python).
#pragma once
#include <filesystem>
#include <memory>

namespace spdlog::sinks {
class sink;
}

namespace dm::run {

class RunLog {
 public:
  explicit RunLog(const std::filesystem::path& out);
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

 private:
  std::shared_ptr<spdlog::sinks::sink> sink_;
};

}  // namespace dm::run
