// report.html: one self-contained file (images inlined as data URIs) for the inspector: summary counts by
// class and by grade, the inspection map, a table of the defects, and per defect a crop of its representative
// image with the mask outline and the measurement drawn on it.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "quantify/defect_record.h"
#include "quantify/grades.h"

namespace dm::report {

struct HtmlInput {
  std::string title;
  std::string scene;
  std::vector<quantify::DefectRecord> const* defects = nullptr;
  std::map<int, std::vector<unsigned char>> crops;  // defect id -> JPEG bytes
  std::vector<unsigned char> mapPng;
  std::vector<quantify::GradeTable> standards;
  std::vector<std::pair<std::string, std::string>> facts;  // run facts shown at the top (label, value)
};

std::string htmlReport(const HtmlInput& in);

}  // namespace dm::report
