// The report's header: what was inspected, by whom, when and how, escaped; empty lines left out.
#include "report/html_report.h"
#include "report/three_js.h"

#include <catch2/catch_test_macros.hpp>

#include <algorithm>

using namespace dm;

TEST_CASE("the report's header says what, who, when and how", "[report][html]") {
  const std::vector<quantify::DefectRecord> none;
  report::HtmlInput in;
  in.title = "Inspection report: Bridge A12";
  in.defects = &none;
  in.header.structure = "Bridge A12, abutment 2";
  in.header.element = "east face";
  in.header.inspector = "A. Engineer <a.engineer@example.org>";
  in.header.inspectionDate = "2026-11-30";
  in.header.method = "defectmap 0.1.0: known poses";
  in.header.device = "reference kernels (no Vulkan)";
  const std::string html = report::htmlReport(in);
  CHECK(html.find("<tr><th class=l>Structure</th><td class=l>Bridge A12, abutment 2</td></tr>") != std::string::npos);
  CHECK(html.find("<tr><th class=l>Element</th><td class=l>east face</td></tr>") != std::string::npos);
  CHECK(html.find("A. Engineer &lt;a.engineer@example.org&gt;") != std::string::npos);  // escaped
  CHECK(html.find("<th class=l>Inspection date</th><td class=l>2026-11-30</td>") != std::string::npos);
  CHECK(html.find("<th class=l>Method</th>") != std::string::npos);
  CHECK(html.find("Organisation") == std::string::npos);  // not given: no empty line
}

TEST_CASE("the report's summary counts grades and borderlines per chosen standard, and says what no standard grades",
          "[report][html]") {
  std::vector<quantify::DefectRecord> defects(4);
  defects[0].id = 1, defects[0].cls = 0, defects[0].grades = {{"T", "within", false, ""}};
  defects[1].id = 2, defects[1].cls = 0, defects[1].grades = {{"T", "exceeds", true, "within"}};
  defects[2].id = 3, defects[2].cls = 0, defects[2].grades = {{"T", "exceeds", false, ""}};
  defects[3].id = 4, defects[3].cls = 2;  // spalling: no table grades it
  quantify::GradeTable t;
  t.id = "T", t.title = "a test table", t.source = "nowhere", t.cls = 0, t.measure = "max_width_mm";
  t.steps = {{"within", 0.3}, {"exceeds", std::nullopt}};
  report::HtmlInput in;
  in.title = "t";
  in.defects = &defects;
  in.standards = {t};
  const std::string html = report::htmlReport(in);
  CHECK(html.find("<td class=l>within</td><td>1</td><td class=z>0</td>") != std::string::npos);
  CHECK(html.find("<td class=l>exceeds</td><td>2</td><td class=bl>1</td>") != std::string::npos);
  CHECK(html.find("No standard chosen for this structure grades: spalling 1.") != std::string::npos);
  // Each defect's card, its grade with the neighbouring one where borderline; the area defect "no standard".
  CHECK(html.find("<div class=defect id=\"d2\">") != std::string::npos);
  CHECK(html.find("T: exceeds <span class=bl>(borderline: within)</span>") != std::string::npos);
  const auto card4 = html.find("<div class=defect id=\"d4\">");
  REQUIRE(card4 != std::string::npos);
  CHECK(html.find("no standard", card4) < html.find("</div>", card4));
  // No map given: no map and no script.
  CHECK(html.find("<div id=map>") == std::string::npos);
  CHECK(html.find("<script>") == std::string::npos);
  CHECK(html.find("@media print") != std::string::npos);
}

TEST_CASE("the report inlines the map's SVG with its pan and zoom", "[report][html]") {
  const std::vector<quantify::DefectRecord> none;
  report::HtmlInput in;
  in.title = "t";
  in.defects = &none;
  in.mapSvg = "<?xml version=\"1.0\"?><svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 10 10\"><g class=\"defect\" "
              "data-id=\"0\"/></svg>";
  const std::string html = report::htmlReport(in);
  CHECK(html.find("<?xml") == std::string::npos);
  const auto map = html.find("<div id=map>");
  REQUIRE(map != std::string::npos);
  CHECK(html.find("<svg xmlns", map) != std::string::npos);
  CHECK(html.find("<script>") > html.find("</svg>"));
  CHECK(html.find("addEventListener('wheel'") != std::string::npos);
}

TEST_CASE("a crack's card plots its width along it, with its band, its mean and the resolution limit", "[report][html]") {
  std::vector<quantify::DefectRecord> defects(1);
  auto& d = defects[0];
  d.id = 3, d.cls = 0;
  d.values = {{"mean_width_mm", 0.42, 0.1, "mm"}};
  d.resolutionLimitMm = 0.2;
  d.width = quantify::WidthInfo{};
  for (int k = 0; k < 12; ++k) d.width->along.push_back({5.0 * k, 0.3 + 0.02 * k, 0.05});
  report::HtmlInput in;
  in.title = "t";
  in.defects = &defects;
  const std::string html = report::htmlReport(in);
  const auto card = html.find("<div class=defect id=\"d3\">");
  REQUIRE(card != std::string::npos);
  const auto plot = html.find("<svg class=widthplot", card);
  REQUIRE(plot != std::string::npos);
  const auto line = html.find("<polyline class=width", plot), end = html.find("\"/>", line);
  REQUIRE(line != std::string::npos);
  const std::string pts = html.substr(line, end - line);
  CHECK(std::count(pts.begin(), pts.end(), ',') == 12);  // one vertex per 5 mm step
  CHECK(html.find("<rect class=limit", plot) < html.find("</svg>", plot));
  CHECK(html.find("<title>mean 0.42 mm</title>", plot) < html.find("</svg>", plot));
  CHECK(html.find(">55</text>", plot) == std::string::npos);  // the x axis ends at the last step, 55 mm, ticks every 10
  CHECK(html.find(">50</text>", plot) < html.find("</svg>", plot));
}

TEST_CASE("the report carries its 3D view's points inline, or says it was not built in", "[report][html]") {
  const std::vector<quantify::DefectRecord> none;
  report::HtmlInput in;
  in.title = "t";
  in.defects = &none;
  for (int k = 0; k < 7; ++k) {
    in.cloud.xyz.insert(in.cloud.xyz.end(), {float(k), 0.f, 1000.f});
    in.cloud.rgb.insert(in.cloud.rgb.end(), {10, 20, 30});
    in.cloud.instance.push_back(static_cast<std::int16_t>(k < 3 ? 0 : -1));
  }
  const std::string html = report::htmlReport(in);
  REQUIRE(html.find("<h2>3D view</h2>") != std::string::npos);
  if (report::threeJs().empty()) {
    CHECK(html.find("The 3D view was not built into this defectmap") != std::string::npos);
  } else {
    CHECK(html.find("<canvas id=view3d>") != std::string::npos);
    CHECK(html.find("{\"count\":7,") != std::string::npos);
    CHECK(html.find("Three.js Authors") != std::string::npos);  // its licence travels with it
  }
  report::HtmlInput empty = in;
  empty.cloud = {};
  CHECK(report::htmlReport(empty).find("<h2>3D view</h2>") == std::string::npos);
}
