// defects.ifc: IFC4X3 (STEP physical file) with the inspected structure as one IfcBuildingElementProxy and
// each defect as an IfcSurfaceFeature (PredefinedType DEFECT) adhering to it (IfcRelAdheresToElement),
// placed at its centroid (mm), each with a body (IfcTriangulatedFaceSet: ifc_geometry.h) and the project
// property set DefectMap_Defect: class, every measurement and its uncertainty in the unit its name says (mm,
// mm², degrees, declared), below_resolution, and the grade per standard (paper 001 §3.5).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "quantify/defect_record.h"
#include "report/ifc_geometry.h"

namespace dm::report {

struct IfcBodies {
  std::vector<FaceSet> defects;  // defects[i] is the body of the i-th defect; empty face set or list: none
  FaceSet host;                  // the structure's surfaces; empty: none
};

std::string ifcText(const std::vector<quantify::DefectRecord>& defects, const IfcBodies& bodies,
                    const std::string& structureName, const std::string& timestampIso);
void writeIfc(const std::filesystem::path& path, const std::vector<quantify::DefectRecord>& defects,
              const IfcBodies& bodies, const std::string& structureName, const std::string& timestampIso);

}  // namespace dm::report
