#include "grades.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "grades_data.h"
#include "io/format_error.h"
#include "core/classes.h"

namespace dm::quantify {

using nlohmann::json;

std::vector<GradeTable> readGrades(std::istream& in, const std::string& source) {
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw io::formatError(source, "", std::string("not valid JSON (") + e.what() + ")");
  }
  if (j.value("format", "") != "defectmap-grades") throw io::formatError(source, "format", "expected \"defectmap-grades\"");
  std::vector<GradeTable> out;
  try {
    for (const auto& t : j.at("standards")) {
      GradeTable g;
      g.id = t.at("id").get<std::string>();
      const std::string where = "standard " + g.id;
      g.title = t.value("title", "");
      g.source = t.at("source").get<std::string>();
      const auto cls = classIndex(t.at("class").get<std::string>());
      if (!cls) throw io::formatError(source, where, "unknown class '" + t.at("class").get<std::string>() + "'");
      g.cls = *cls;
      g.measure = t.at("measure").get<std::string>();
      double last = -1e300;
      const auto& steps = t.at("grades");
      for (std::size_t i = 0; i < steps.size(); ++i) {
        GradeTable::Step s{steps[i].at("grade").get<std::string>(), std::nullopt};
        if (steps[i].contains("below")) {
          s.below = steps[i]["below"].get<double>();
          if (!(*s.below > last)) throw io::formatError(source, where, "thresholds must increase");
          last = *s.below;
        } else if (i + 1 != steps.size()) {
          throw io::formatError(source, where, "only the last grade may have no 'below'");
        }
        g.steps.push_back(s);
      }
      if (g.steps.empty() || g.steps.back().below) throw io::formatError(source, where, "the last grade must have no 'below'");
      out.push_back(std::move(g));
    }
  } catch (const json::exception& e) {
    throw io::formatError(source, "", std::string("unexpected value (") + e.what() + ")");
  }
  return out;
}

std::string builtinGradesText() { return kGradesJson; }

const std::vector<GradeTable>& builtinGrades() {
  static const std::vector<GradeTable> tables = [] {
    std::istringstream in(kGradesJson);
    return readGrades(in, "built-in grades.json");
  }();
  return tables;
}

Grade grade(const GradeTable& t, double value, double uncertainty) {
  auto indexOf = [&](double v) {
    for (std::size_t i = 0; i < t.steps.size(); ++i)
      if (!t.steps[i].below || v < *t.steps[i].below) return i;
    return t.steps.size() - 1;
  };
  Grade g{t.id, t.steps[indexOf(value)].grade, false, ""};
  const std::size_t lo = indexOf(value - uncertainty), hi = indexOf(value + uncertainty), mid = indexOf(value);
  if (lo != mid || hi != mid) {
    g.borderline = true;
    g.otherGrade = t.steps[hi != mid ? hi : lo].grade;
  }
  return g;
}

std::vector<GradeTable> loadGradeTables(const std::string& file, const std::vector<std::string>& standards) {
  std::vector<GradeTable> tables;
  if (!file.empty()) {
    std::ifstream in(file);
    if (!in) throw io::FormatError(file + ": cannot be opened");
    tables = readGrades(in, file);
  } else {
    tables = builtinGrades();
  }
  if (standards.empty()) return tables;
  std::vector<GradeTable> chosen;
  for (const auto& id : standards) {
    auto it = std::find_if(tables.begin(), tables.end(), [&](const auto& t) { return t.id == id; });
    if (it == tables.end()) throw std::runtime_error("quantify.standards: no table '" + id + "' in the grades file");
    chosen.push_back(*it);
  }
  return chosen;
}

}  // namespace dm::quantify
