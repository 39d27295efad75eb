// defects.json: the result of a run (schema: host/report/defects.schema.json, validated in the tests).
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quantify/defect_record.h"
#include "quantify/grades.h"
#include "quantify/mask_margin.h"

namespace dm::report {

struct DefectsSummary {
  std::string scene;
  int frames = 0, framesUsed = 0;
  std::size_t points = 0, defectPoints = 0;
  std::string poses;  // where the poses came from
  std::string pointsHash;  // XXH3-64 of the points.ply written beside it (empty: none)
  quantify::MaskMargin maskMargin;  // the detector's mask margin measured on the run's images
};

nlohmann::json defectsJson(const std::vector<quantify::DefectRecord>& defects, const DefectsSummary& summary,
                           const std::vector<quantify::GradeTable>& standards);
std::string defectsSchema();

}  // namespace dm::report
