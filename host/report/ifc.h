// defects.ifc: IFC4X3 (STEP physical file) with the inspected structure as one IfcBuildingElementProxy and
// each defect as an IfcSurfaceFeature (PredefinedType DEFECT) adhering to it (IfcRelAdheresToElement),
// placed at its centroid (mm), with a property set Pset_defectmap_Defect: class, measurements with their
// uncertainties, and the grade per standard (paper 001 §3.5).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "quantify/defect_record.h"

namespace dm::report {

std::string ifcText(const std::vector<quantify::DefectRecord>& defects, const std::string& structureName,
                    const std::string& timestampIso);
void writeIfc(const std::filesystem::path& path, const std::vector<quantify::DefectRecord>& defects,
              const std::string& structureName, const std::string& timestampIso);

}  // namespace dm::report
