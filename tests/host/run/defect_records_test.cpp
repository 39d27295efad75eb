// A defect's record from its views and points (defect_records.h): the median over views with their disagreement
// in its uncertainty, an area defect's area from its points when every view cuts it, and from the views whose boundary
// the image checked where any did.
#include "run/defect_records.h"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <cmath>

using namespace dm;
using Catch::Approx;

namespace {

quantify::MeasuredView areaView(int frame, double area, double u, bool truncated) {
  quantify::MeasuredView v;
  v.frame = frame;
  v.truncated = truncated;
  v.values = {{"area_mm2", area, u, "mm2"}, {"pixel_size_mm", 0.4 + 0.1 * frame, 0, "mm"}};
  return v;
}

// A 400 x 300 mm patch on a plane tilted about x, sampled on a 2.5 mm grid (as the densified cloud is).
struct Patch {
  cluster::Instance instance;
  quantify::InstancePoints points;
  vote::Labels labels;
};
Patch patch() {
  Patch p;
  p.instance.cls = 2;
  p.points.cls = 2;
  const double c = std::cos(0.5), s = std::sin(0.5);
  for (double x = 0; x < 400; x += 2.5)
    for (double y = 0; y < 300; y += 2.5) {
      p.instance.points.push_back(static_cast<std::uint32_t>(p.points.points.size()));
      p.points.points.emplace_back(static_cast<float>(1000 + x), static_cast<float>(200 + c * y), static_cast<float>(3000 + s * y));
    }
  p.instance.centroid = Eigen::Vector3d(1200, 200 + c * 150, 3000 + s * 150);
  p.instance.axes.col(0) = Eigen::Vector3d::UnitX();
  p.instance.axes.col(1) = Eigen::Vector3d(0, c, s);
  p.instance.axes.col(2) = Eigen::Vector3d(0, -s, c);
  p.labels.vd.assign(p.points.points.size(), 1.0f);
  p.labels.vc.assign(p.points.points.size(), 1.0f);
  p.labels.cls.assign(p.points.points.size(), 2);
  return p;
}

quantify::DefectRecord record(const Patch& p, const std::vector<quantify::MeasuredView>& views) {
  std::vector<quantify::ViewHits> hits;
  std::map<int, quantify::MeasuredView> measured;
  for (const auto& v : views) hits.push_back({v.frame, 100, 1000}), measured[v.frame] = v;
  return run::defectRecord(p.instance, p.labels, p.points, hits, measured, 2.5, {});
}

}  // namespace

TEST_CASE("the median over views carries their disagreement in its uncertainty", "[run][quantify]") {
  const std::vector<quantify::MeasuredView> views = {areaView(0, 1000, 20, false), areaView(1, 1100, 20, false),
                                                     areaView(2, 1500, 20, false)};
  const auto values = quantify::medianValues(views);
  const auto& a = values[0];
  CHECK(a.value == 1100);
  // Deviations 100, 0, 400: MAD 100; the median's 95 % half-width 1.96 x 1.2533 x 1.4826 x 100 / sqrt(3).
  const double spread = 1.96 * 1.2533 * 1.4826 * 100 / std::sqrt(3.0);
  CHECK(a.uncertainty == Approx(std::hypot(20.0, spread)));
  CHECK(values[1].uncertainty == 0);  // a pixel size is not measured: the views differ in it by design
  // Views that agree keep their own uncertainty; one view has no scatter to add.
  CHECK(quantify::medianValues({areaView(0, 1000, 20, false), areaView(1, 1000, 25, false)})[0].uncertainty == Approx(22.5));
  CHECK(quantify::medianValues({areaView(0, 1000, 20, false)})[0].uncertainty == 20);
}

TEST_CASE("an area every view cuts is measured on its points", "[run][quantify]") {
  const Patch p = patch();
  // Every view holds about half of it.
  const auto cut = record(p, {areaView(0, 61000, 900, true), areaView(1, 58000, 900, true), areaView(2, 64000, 900, true)});
  CHECK(cut.areaSource == "points");
  const auto* a = cut.find("area_mm2");
  REQUIRE(a);
  CHECK(a->value == Approx(120000).epsilon(0.02));
  CHECK(std::abs(a->value - 120000) <= a->uncertainty);
  CHECK(cut.find("area_points_mm2"));
  // A view that sees it whole stands, whatever its points say.
  const auto whole = record(p, {areaView(0, 61000, 900, true), areaView(1, 118000, 900, false)});
  CHECK(whole.areaSource == "image");
  CHECK(whole.find("area_mm2")->value == 118000);
  // Views that cut it but cover as much as its points keep the images' figure.
  const auto covered = record(p, {areaView(0, 121000, 2000, true), areaView(1, 119500, 2000, true)});
  CHECK(covered.areaSource == "image");
  CHECK(covered.find("area_mm2")->value == Approx(120250));
}

TEST_CASE("an area's views whose boundary the image checked stand for it, where any did", "[run][quantify]") {
  const Patch p = patch();
  auto checkedView = [](int frame, double area, double u, bool checked) {
    auto v = areaView(frame, area, u, false);
    v.boundaryChecked = checked;
    v.boundary = checked ? "image" : "mask";
    return v;
  };
  // Two views kept the mask as drawn (no contrast there: 13 % too large), one refined it from the image.
  const auto r = record(p, {checkedView(0, 135600, 16000, false), checkedView(1, 135000, 16000, false),
                            checkedView(2, 119000, 1500, true)});
  CHECK(r.areaSource == "image");
  CHECK(r.find("area_mm2")->value == 119000);
  // None checked: the median of them all, as before.
  const auto none = record(p, {checkedView(0, 135600, 16000, false), checkedView(1, 135000, 16000, false),
                               checkedView(2, 119000, 16000, false)});
  CHECK(none.find("area_mm2")->value == 135000);
}
