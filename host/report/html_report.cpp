#include "html_report.h"

#include <cstdio>
#include <sstream>

#include "detect/annotations.h"
#include "core/classes.h"

namespace dm::report {

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string fmt(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  std::string s = b;
  // A value that rounds to zero is "0", not "-0".
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string measured(const quantify::DefectRecord& d, const std::string& key, int digits) {
  const auto* v = d.find(key);
  if (!v) return "";
  return fmt(v->value, digits) + " &plusmn; " + fmt(v->uncertainty, digits);
}

}  // namespace

std::string htmlReport(const HtmlInput& in) {
  const auto& defects = *in.defects;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << esc(in.title) << "</title>\n<style>"
    << "body{font-family:sans-serif;margin:2em;color:#222}table{border-collapse:collapse;margin:1em 0}"
    << "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}td.l,th.l{text-align:left}"
    << ".defect{display:inline-block;vertical-align:top;margin:0 1em 1em 0;width:330px;font-size:13px}"
    << ".defect img{max-width:320px;border:1px solid #999}.sw{display:inline-block;width:12px;height:12px;margin-right:4px}"
    << "img.map{max-width:100%;border:1px solid #999}@media print{.defect{page-break-inside:avoid}}</style></head><body>\n";
  h << "<h1>" << esc(in.title) << "</h1>\n";
  // The header: what, who, when, how.
  const ReportHeader& hd = in.header;
  h << "<table class=header>";
  for (const auto& [k, v] : {std::pair{"Structure", hd.structure}, std::pair{"Element", hd.element},
                             std::pair{"Inspection date", hd.inspectionDate}, std::pair{"Inspector", hd.inspector},
                             std::pair{"Organisation", hd.organisation}, std::pair{"Sequence", hd.sequence},
                             std::pair{"Method", hd.method}, std::pair{"Device", hd.device},
                             std::pair{"Report generated", hd.generated}})
    if (!v.empty()) h << "<tr><th class=l>" << k << "</th><td class=l>" << esc(v) << "</td></tr>";
  h << "</table>\n<p>Scene: <code>" << esc(in.scene) << "</code></p>\n<table>";
  for (const auto& [k, v] : in.facts) h << "<tr><th class=l>" << esc(k) << "</th><td class=l>" << esc(v) << "</td></tr>";
  h << "</table>\n<h2>Summary</h2>\n<table><tr><th class=l>class</th><th>defects</th></tr>";
  int counts[kClassCount] = {};
  for (const auto& d : defects) ++counts[d.cls];
  for (int c = 0; c < kClassCount; ++c)
    if (counts[c]) h << "<tr><td class=l>" << kClasses[c].label << "</td><td>" << counts[c] << "</td></tr>";
  h << "<tr><th class=l>all</th><th>" << defects.size() << "</th></tr></table>\n";
  for (const auto& t : in.standards) {
    std::map<std::string, int> byGrade;
    for (const auto& d : defects)
      for (const auto& g : d.grades)
        if (g.standard == t.id) ++byGrade[g.grade];
    if (byGrade.empty()) continue;
    h << "<p><b>" << esc(t.id) << "</b> (" << esc(t.title) << "): ";
    bool first = true;
    for (const auto& s : t.steps)
      if (byGrade.count(s.grade)) h << (first ? "" : ", ") << esc(s.grade) << " " << byGrade[s.grade], first = false;
    h << "<br><small>" << esc(t.source) << "</small></p>\n";
  }
  if (!in.mapPng.empty())
    h << "<h2>Inspection map</h2>\n<img class=map alt=\"inspection map\" src=\"data:image/png;base64," << detect::base64Encode(in.mapPng) << "\">\n";
  h << "<h2>Defects</h2>\n<table><tr><th>id</th><th class=l>class</th><th>points</th><th>centroid (mm)</th>"
    << "<th>length (mm)</th><th>mean width (mm)</th><th>max width (mm)</th><th>area (mm&sup2;)</th><th class=l>grades</th><th class=l>image</th></tr>\n";
  for (const auto& d : defects) {
    h << "<tr><td>" << d.id << "</td><td class=l>" << kClasses[d.cls].label << "</td><td>" << d.points << "</td><td>"
      << fmt(d.centroid.x(), 0) << ", " << fmt(d.centroid.y(), 0) << ", " << fmt(d.centroid.z(), 0) << "</td><td>"
      << measured(d, "length_mm", 1) << "</td><td>" << (d.belowResolution ? "&lt; " + fmt(d.resolutionLimitMm, 2) : measured(d, "mean_width_mm", 2))
      << "</td><td>" << measured(d, "max_width_mm", 2) << "</td><td>" << measured(d, "area_mm2", 0) << "</td><td class=l>";
    for (const auto& g : d.grades) h << esc(g.standard) << ": " << esc(g.grade) << (g.borderline ? " (borderline)" : "") << "<br>";
    h << "</td><td class=l>" << (d.views.empty() ? "" : esc(d.views[0].image)) << "</td></tr>\n";
  }
  h << "</table>\n<h2>Representative images</h2>\n";
  for (const auto& d : defects) {
    h << "<div class=defect><b>#" << d.id << " " << kClasses[d.cls].label << "</b>";
    if (!d.views.empty()) h << " in " << esc(d.views[0].image);
    h << "<br>";
    const auto it = in.crops.find(d.id);
    if (it != in.crops.end()) h << "<img alt=\"defect " << d.id << "\" src=\"data:image/jpeg;base64," << detect::base64Encode(it->second) << "\"><br>";
    if (isLineClass(d.cls))
      h << "length " << measured(d, "length_mm", 1) << " mm, width " << (d.belowResolution ? "&lt; " + fmt(d.resolutionLimitMm, 2) : measured(d, "mean_width_mm", 2))
        << " mm (max " << measured(d, "max_width_mm", 2) << ")";
    else
      h << "area " << measured(d, "area_mm2", 0) << " mm&sup2;, " << measured(d, "length_mm", 0) << " &times; " << measured(d, "width_mm", 0) << " mm";
    h << "</div>\n";
  }
  h << "<p><small>Uncertainties are 95 % intervals from the pixel footprint, the image noise and the depth noise at the "
       "measured distance. Generated by defectmap.</small></p>\n</body></html>\n";
  return h.str();
}

}  // namespace dm::report
