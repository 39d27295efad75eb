// What to tell a user when a COLMAP step fails: the step, the reason COLMAP printed (its known messages
// translated, else its last error line), and what to try. Pure text functions, tested without COLMAP.
#pragma once
#include <string>
#include <vector>

namespace dm::sfm {

// Keeps the lines of one step's output that explain a failure (COLMAP's errors, failed checks, warnings).
class StepDiagnosis {
 public:
  void line(const std::string& text);
  // The reason, in words: a known message explained, else COLMAP's last error line; "" when none was seen.
  std::string reason() const;

 private:
  std::vector<std::string> errors_;
  std::string known_;
};

// What to try after `step` failed: config keys and dataset options (README "Config").
std::string colmapAdvice(const std::string& step);

// The names of what was left out, for a message: "a, b, c, d, e, ... and K more".
std::string nameList(const std::vector<std::string>& names);

}  // namespace dm::sfm
