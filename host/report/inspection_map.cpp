#include "inspection_map.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "io/atomic_write.h"
#include "core/classes.h"

namespace dm::report {

using Eigen::Vector3d;

PlaneSegmentation segmentPlanes(const std::vector<Eigen::Vector3f>& pts, const Vector3d& upIn, double thr, int maxPlanes) {
  PlaneSegmentation seg;
  seg.planeOf.assign(pts.size(), -1);
  if (pts.size() < 10) return seg;
  const Vector3d up = upIn.norm() > 0 ? upIn.normalized() : Vector3d(0, -1, 0);
  std::mt19937_64 rng(12345);
  // Work on a subsample for the hypotheses.
  std::vector<std::uint32_t> remaining(pts.size());
  for (std::uint32_t i = 0; i < pts.size(); ++i) remaining[i] = i;
  const std::size_t minPoints = std::max<std::size_t>(200, pts.size() / 40);
  for (int plane = 0; plane < maxPlanes && remaining.size() >= minPoints; ++plane) {
    std::vector<std::uint32_t> sample;
    const std::size_t stride = std::max<std::size_t>(1, remaining.size() / 20000);
    for (std::size_t i = 0; i < remaining.size(); i += stride) sample.push_back(remaining[i]);
    Vector3d bestN = Vector3d::UnitZ();
    double bestD = 0;
    std::size_t bestCount = 0;
    std::uniform_int_distribution<std::size_t> pick(0, sample.size() - 1);
    for (int it = 0; it < 400; ++it) {
      const Vector3d a = pts[sample[pick(rng)]].cast<double>(), b = pts[sample[pick(rng)]].cast<double>(),
                     c = pts[sample[pick(rng)]].cast<double>();
      Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-6) continue;
      n.normalize();
      const double d = -n.dot(a);
      std::size_t count = 0;
      for (auto i : sample) count += std::abs(n.dot(pts[i].cast<double>()) + d) < thr;
      if (count > bestCount) bestCount = count, bestN = n, bestD = d;
    }
    // Least-squares refit on the inliers.
    std::vector<std::uint32_t> in, out;
    for (auto i : remaining) (std::abs(bestN.dot(pts[i].cast<double>()) + bestD) < thr ? in : out).push_back(i);
    if (in.size() < minPoints) break;
    Vector3d mean = Vector3d::Zero();
    for (auto i : in) mean += pts[i].cast<double>();
    mean /= in.size();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (auto i : in) cov += (pts[i].cast<double>() - mean) * (pts[i].cast<double>() - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    MapPlane p;
    p.normal = es.eigenvectors().col(0);
    p.origin = mean;
    // u level (perpendicular to up), v = up within the plane; a floor-like plane takes u from its main axis.
    Vector3d u = up.cross(p.normal);
    if (u.norm() < 0.3) u = es.eigenvectors().col(2);
    u = (u - u.dot(p.normal) * p.normal).normalized();
    Vector3d v = p.normal.cross(u);
    if (v.dot(up) < 0) u = -u, v = -v;
    p.u = u;
    p.v = v;
    std::vector<double> us, vs;
    for (auto i : in) {
      const Vector3d q = pts[i].cast<double>() - mean;
      us.push_back(q.dot(u));
      vs.push_back(q.dot(v));
    }
    auto pct = [](std::vector<double> x, double q) {
      std::nth_element(x.begin(), x.begin() + static_cast<long>(q * (x.size() - 1)), x.end());
      return x[static_cast<std::size_t>(q * (x.size() - 1))];
    };
    p.u0 = pct(us, 0.002);
    p.u1 = pct(us, 0.998);
    p.v0 = pct(vs, 0.002);
    p.v1 = pct(vs, 0.998);
    p.points = in.size();
    for (auto i : in) seg.planeOf[i] = static_cast<int>(seg.planes.size());
    seg.planes.push_back(p);
    remaining = std::move(out);
  }
  return seg;
}

namespace {

struct Panel {
  int plane;
  int x = 0, y = 0, w = 0, h = 0;  // pixels on the canvas
};

std::string hex(const std::array<std::uint8_t, 3>& c) {
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", c[0], c[1], c[2]);
  return b;
}

}  // namespace

std::pair<int, int> writeInspectionMap(const MapInput& in, const PlaneSegmentation& seg, const std::filesystem::path& png,
                                       const std::filesystem::path& svg) {
  const auto& pts = *in.points;
  const auto& defects = *in.defects;
  // Which plane each defect belongs to: the one holding most of its points.
  std::map<int, std::map<int, int>> votes;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if ((*in.instanceOf)[i] >= 0 && seg.planeOf[i] >= 0) ++votes[(*in.instanceOf)[i]][seg.planeOf[i]];
  std::map<int, int> planeOfDefect;
  for (const auto& d : defects) {
    int best = -1, bestN = 0;
    for (const auto& [p, n] : votes[d.id])
      if (n > bestN) best = p, bestN = n;
    if (best < 0 && !seg.planes.empty()) {  // nearest plane to its centroid
      double bd = 1e300;
      for (std::size_t p = 0; p < seg.planes.size(); ++p) {
        const double dist = std::abs(seg.planes[p].normal.dot(d.centroid - seg.planes[p].origin));
        if (dist < bd) bd = dist, best = static_cast<int>(p);
      }
    }
    planeOfDefect[d.id] = best;
  }
  // Layout: panels left to right, wrapped to rows at most ~8000 px wide.
  double ppm = in.pixelsPerMetre;
  double totalW = 0;
  for (const auto& p : seg.planes) totalW += (p.u1 - p.u0) / 1000.0;
  if (totalW * ppm > 16000) ppm = 16000 / totalW;
  const double pxPerMm = ppm / 1000.0;
  const int margin = 40, titleH = 28, legendH = 90;
  std::vector<Panel> panels;
  int x = margin, y = margin, rowH = 0, canvasW = 0;
  for (std::size_t p = 0; p < seg.planes.size(); ++p) {
    const auto& pl = seg.planes[p];
    Panel pn{static_cast<int>(p)};
    pn.w = std::max(20, static_cast<int>(std::ceil((pl.u1 - pl.u0) * pxPerMm)));
    pn.h = std::max(20, static_cast<int>(std::ceil((pl.v1 - pl.v0) * pxPerMm)));
    if (x > margin && x + pn.w > 8000) {
      x = margin;
      y += rowH + titleH + margin;
      rowH = 0;
    }
    pn.x = x;
    pn.y = y + titleH;
    char title[128];
    std::snprintf(title, sizeof title, "surface %zu  (%.2f x %.2f m)", p + 1, (pl.u1 - pl.u0) / 1000, (pl.v1 - pl.v0) / 1000);
    int base = 0;
    const int titleW = cv::getTextSize(title, cv::FONT_HERSHEY_SIMPLEX, 0.55, 1, &base).width;
    x += std::max(pn.w, titleW) + margin;
    rowH = std::max(rowH, pn.h);
    canvasW = std::max(canvasW, x);
    panels.push_back(pn);
  }
  const int canvasH = y + rowH + titleH + margin + legendH;
  canvasW = std::max(canvasW, 700);
  cv::Mat img(canvasH, canvasW, CV_8UC3, cv::Scalar(255, 255, 255));
  auto toPanel = [&](const Panel& pn, const Vector3d& q) {
    const auto& pl = seg.planes[pn.plane];
    const Vector3d d = q - pl.origin;
    return cv::Point2d(pn.x + (d.dot(pl.u) - pl.u0) * pxPerMm, pn.y + (pl.v1 - d.dot(pl.v)) * pxPerMm);
  };
  const int dot = std::max(1, static_cast<int>(std::ceil(in.voxelMm * pxPerMm)));
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << canvasW << "\" height=\"" << canvasH
    << "\" viewBox=\"0 0 " << canvasW << ' ' << canvasH << "\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (const auto& pn : panels) {
    const auto& pl = seg.planes[pn.plane];
    cv::rectangle(img, {pn.x - 1, pn.y - 1, pn.w + 2, pn.h + 2}, cv::Scalar(160, 160, 160), 1);
    char title[128];
    std::snprintf(title, sizeof title, "surface %d  (%.2f x %.2f m)", pn.plane + 1, (pl.u1 - pl.u0) / 1000, (pl.v1 - pl.v0) / 1000);
    cv::putText(img, title, {pn.x, pn.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    s << "<text x=\"" << pn.x << "\" y=\"" << pn.y - 8 << "\" font-size=\"14\">" << title << "</text>\n";
    s << "<rect x=\"" << pn.x << "\" y=\"" << pn.y << "\" width=\"" << pn.w << "\" height=\"" << pn.h
      << "\" fill=\"none\" stroke=\"#a0a0a0\"/>\n";
  }
  // Surface points: light grey shading from their colour; the SVG gets each panel's hull.
  std::vector<std::vector<cv::Point>> hulls(panels.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int p = seg.planeOf[i];
    if (p < 0) continue;
    const auto q = toPanel(panels[p], pts[i].cast<double>());
    const auto& c = (*in.rgb)[i];
    const double g = 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
    const int shade = static_cast<int>(150 + 0.4 * g);
    cv::rectangle(img, cv::Rect(int(q.x) - dot / 2, int(q.y) - dot / 2, dot, dot), cv::Scalar(shade, shade, shade), cv::FILLED);
    if (i % 7 == 0) hulls[p].emplace_back(int(q.x), int(q.y));
  }
  for (std::size_t p = 0; p < panels.size(); ++p) {
    if (hulls[p].size() < 3) continue;
    std::vector<cv::Point> h;
    cv::convexHull(hulls[p], h);
    s << "<polygon fill=\"#e6e6e6\" stroke=\"none\" points=\"";
    for (const auto& q : h) s << q.x << ',' << q.y << ' ';
    s << "\"/>\n";
  }
  // Defect points in class colours.
  std::map<int, int> clsOf;
  for (const auto& d : defects) clsOf[d.id] = d.cls;
  std::map<int, int> svgCount;
  s << "<g stroke=\"none\">\n";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int id = (*in.instanceOf)[i];
    if (id < 0 || !clsOf.count(id)) continue;
    const int p = planeOfDefect[id];
    if (p < 0) continue;
    const auto q = toPanel(panels[p], pts[i].cast<double>());
    const auto c = classColour(clsOf[id]);
    cv::circle(img, cv::Point(int(q.x), int(q.y)), std::max(1, dot), cv::Scalar(c[2], c[1], c[0]), cv::FILLED);
    if (svgCount[id]++ < 4000)
      s << "<circle cx=\"" << int(q.x) << "\" cy=\"" << int(q.y) << "\" r=\"" << std::max(1, dot) << "\" fill=\"" << hex(c) << "\"/>\n";
  }
  s << "</g>\n";
  for (const auto& d : defects) {
    const int p = planeOfDefect[d.id];
    if (p < 0) continue;
    const auto q = toPanel(panels[p], d.centroid);
    const std::string label = std::to_string(d.id);
    cv::putText(img, label, {int(q.x) + 6, int(q.y) - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    s << "<text x=\"" << int(q.x) + 6 << "\" y=\"" << int(q.y) - 6 << "\" font-size=\"12\">" << label << "</text>\n";
  }
  // Scale bar (0.5 m, or 0.1 m on small maps) and legend.
  const double barMm = canvasW / pxPerMm > 3000 ? 1000 : canvasW / pxPerMm > 800 ? 500 : 100;
  const int by = canvasH - legendH + 20, bx = margin, bw = static_cast<int>(barMm * pxPerMm);
  cv::rectangle(img, {bx, by, bw, 8}, cv::Scalar(0, 0, 0), cv::FILLED);
  const std::string barText = barMm >= 1000 ? "1 m" : std::to_string(int(barMm)) + " mm";
  cv::putText(img, barText, {bx + bw + 8, by + 9}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  s << "<rect x=\"" << bx << "\" y=\"" << by << "\" width=\"" << bw << "\" height=\"8\" fill=\"black\"/>\n<text x=\""
    << bx + bw + 8 << "\" y=\"" << by + 9 << "\" font-size=\"13\">" << barText << "</text>\n";
  int lx = margin;
  const int ly = by + 40;
  std::vector<bool> present(9, false);
  for (const auto& d : defects) present[d.cls] = true;
  for (int c = 0; c < kClassCount; ++c) {
    if (!present[c]) continue;
    const auto col = classColour(c);
    cv::rectangle(img, {lx, ly - 10, 14, 14}, cv::Scalar(col[2], col[1], col[0]), cv::FILLED);
    const std::string name(kClasses[c].label);  // for people: "rebar exposure"
    cv::putText(img, name, {lx + 20, ly + 2}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    s << "<rect x=\"" << lx << "\" y=\"" << ly - 10 << "\" width=\"14\" height=\"14\" fill=\"" << hex(col) << "\"/>\n<text x=\""
      << lx + 20 << "\" y=\"" << ly + 2 << "\" font-size=\"13\">" << name << "</text>\n";
    int base = 0;
    lx += 40 + cv::getTextSize(name, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base).width;
  }
  s << "</svg>\n";
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", img, bytes)) throw std::runtime_error("cannot encode " + png.string());
  io::writeAtomic(png, std::string(bytes.begin(), bytes.end()));
  io::writeAtomic(svg, s.str());
  return {canvasW, canvasH};
}

}  // namespace dm::report
