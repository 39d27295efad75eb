// report.html: one self-contained file that works offline (images inlined as data URIs, no script or font from
// the network) for the inspector: a header (what, who, when, how), counts by class and by grade under the
// standards chosen for the structure, the inspection map inline as SVG with pan and zoom, a table of the
// defects, and per defect a card: a crop of its representative image with its outline and a scale bar, its
// measurements with their 95 % intervals, its votes and its grades. A print stylesheet lays it out on A4.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "quantify/defect_record.h"
#include "quantify/grades.h"

namespace dm::report {

// The report's header: what was inspected, by whom, when, and how (each line shown as given; the caller fills
// defaults).
struct ReportHeader {
  std::string structure, element, inspector, organisation, inspectionDate, sequence;
  std::string method;     // e.g. "defectmap 0.1.0: known poses, two-stage voting (0.5 / 0.5), ..."
  std::string device;
  std::string generated;  // when the report was written (UTC)
};

// The labelled cloud for the report's 3D view, already thinned (every defect point first, then an even share of
// the rest): positions (mm, world), colours, and the defect id of each point (-1: none).
struct ReportCloud {
  std::vector<float> xyz;
  std::vector<std::uint8_t> rgb;
  std::vector<std::int16_t> instance;
  float pointMm = 2.5f;  // the points' spacing
  std::array<float, 3> up{0, -1, 0}, eye{0, 0, -1000};  // the world's up and where the cameras were (mean centre)
  std::array<float, 3> centre{0, 0, 0};  // what the view looks at first: the middle of the points' 5-95 % box
  float radius = 1000;                   // and half that box's diagonal (mm)
};

struct HtmlInput {
  std::string title;
  std::string scene;
  ReportHeader header;
  std::vector<quantify::DefectRecord> const* defects = nullptr;
  std::map<int, std::vector<unsigned char>> crops;  // defect id -> JPEG bytes
  std::vector<unsigned char> mapPng;   // shown when there is no SVG
  std::string mapSvg;                  // inspection_map.svg's text: inline, with pan and zoom
  ReportCloud cloud;                   // the 3D view (when three.js is built in and the cloud is not empty)
  std::vector<quantify::GradeTable> standards;
  std::vector<std::pair<std::string, std::string>> facts;  // run facts shown at the top (label, value)
};

std::string htmlReport(const HtmlInput& in);

}  // namespace dm::report
