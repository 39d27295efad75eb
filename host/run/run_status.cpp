#include "run_status.h"

#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <stdexcept>
#include <vector>

#include "io/atomic_write.h"

namespace dm::run {

namespace fs = std::filesystem;
using nlohmann::json;

const char* const kRunOutputs[] = {"defects.json", "points.ply", "points.las", "inspection_map.png", "inspection_map.svg",
                                   "report.html",  "defects.ifc", "sparse",            nullptr};

namespace {

json readRunJson(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return nullptr;
  const json j = json::parse(in, nullptr, false);
  return j.is_object() && j.value("format", "") == "defectmap-run" ? j : json(nullptr);
}

}  // namespace

std::string isoNowUtc() {
  const std::time_t t = std::time(nullptr);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return b;
}

void checkRunFolder(const fs::path& out) {
  if (!fs::exists(out)) return;
  if (!fs::is_directory(out)) throw std::runtime_error(out.string() + ": exists and is not a folder");
  if (fs::is_empty(out) || !readRunJson(out / "run.json").is_null()) return;
  throw std::runtime_error(out.string() + ": exists and is not a defectmap run folder (no run.json of a run); not writing into it");
}

namespace {

// io::temporarySibling's names: ".NAME.tmpPID-N".
bool isOurTemporary(const std::string& name) {
  static const std::regex pattern(R"(^\..+\.tmp[0-9]+-[0-9]+$)");
  return std::regex_match(name, pattern);
}

void removeOutputs(const fs::path& out) {
  for (const char* const* name = kRunOutputs; *name; ++name) {
    std::error_code ec;
    fs::remove_all(out / *name, ec);
    if (ec) throw std::runtime_error((out / *name).string() + ": cannot remove the earlier run's output: " + ec.message());
  }
}

}  // namespace

void startRun(const fs::path& out) {
  checkRunFolder(out);
  fs::create_directories(out);
  removeOutputs(out);
  // What a run killed in the middle of a write left (a second Ctrl-C, a crash, the power).
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(out); it != fs::recursive_directory_iterator(); ++it)
    if (isOurTemporary(it->path().filename().string())) stale.push_back(it->path());
  for (const auto& p : stale) fs::remove_all(p);
  const json j = {{"format", "defectmap-run"}, {"status", "running"}, {"started", isoNowUtc()}};
  io::writeAtomic(out / "run.json", j.dump(1) + "\n");
}

void failRun(const fs::path& out, const std::string& error) noexcept {
  try {
    json j = readRunJson(out / "run.json");
    if (j.is_null() || j.value("status", "") != "running") return;
    removeOutputs(out);  // what the failed run had written: a partial result is not a result
    j["status"] = "failed";
    j["error"] = error;
    j["ended"] = isoNowUtc();
    io::writeAtomic(out / "run.json", j.dump(1) + "\n");
  } catch (...) {
  }
}

}  // namespace dm::run
