// The report's header: what was inspected, by whom, when and how, escaped; empty lines left out.
#include "report/html_report.h"

#include <catch2/catch_test_macros.hpp>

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
