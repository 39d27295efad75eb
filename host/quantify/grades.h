// Condition grading from a data file of thresholds keyed by standard (host/quantify/grades.json is built in;
// a user's file can replace it). A measurement with its 95 % interval gets the grade of its value, and is
// marked borderline when the interval reaches into a neighbouring grade.
#pragma once
#include <istream>
#include <optional>
#include <string>
#include <vector>

namespace dm::quantify {

struct GradeTable {
  std::string id, title, source;
  int cls = 0;          // the class it grades
  std::string measure;  // a measurement key of defects.json, e.g. "max_width_mm"
  struct Step {
    std::string grade;
    std::optional<double> below;  // upper bound (exclusive); none for the last grade
  };
  std::vector<Step> steps;
};

struct Grade {
  std::string standard, grade;
  bool borderline = false;
  std::string otherGrade;  // the neighbouring grade the interval reaches, when borderline
};

// Throws io::FormatError naming the source and the table.
std::vector<GradeTable> readGrades(std::istream& in, const std::string& source);
const std::vector<GradeTable>& builtinGrades();
std::string builtinGradesText();

Grade grade(const GradeTable& table, double value, double uncertainty);

// The tables a run grades by: those of `file` (the built-in ones when empty), only the `standards` named (all when
// empty). Throws naming the file, or the standard it does not hold.
std::vector<GradeTable> loadGradeTables(const std::string& file, const std::vector<std::string>& standards);

}  // namespace dm::quantify
