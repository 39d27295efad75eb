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
#include "surface_names.h"

namespace dm::report {

using Eigen::Vector3d;

PlaneSegmentation segmentPlanes(const std::vector<Eigen::Vector3f>& pts, const Vector3d& upIn, double thr, int maxPlanes) {
  PlaneSegmentation seg;
  seg.planeOf.assign(pts.size(), -1);
  const Vector3d up = upIn.norm() > 0 ? upIn.normalized() : Vector3d(0, -1, 0);
  seg.up = up;
  if (pts.size() < 10) return seg;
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

// The world axis a panel direction runs along: "+x", "-z"; "up" where it is the world's up.
std::string worldAxis(const Vector3d& d) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(d[i]) > std::abs(d[k])) k = i;
  return std::string(d[k] < 0 ? "-" : "+") + "xyz"[k];
}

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
  // Each panel's title: its number, its name by orientation and position, its size.
  auto titleOf = [&](int p) {
    const auto& pl = seg.planes[p];
    char size[64];
    std::snprintf(size, sizeof size, "  (%.2f x %.2f m)", (pl.u1 - pl.u0) / 1000, (pl.v1 - pl.v0) / 1000);
    return std::to_string(p + 1) + ": " + surfaceName(pl, seg.up, in.viewpoint) + size;
  };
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
    const std::string title = titleOf(static_cast<int>(p));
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
  s << "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"6\" markerHeight=\"6\" "
       "orient=\"auto\"><path d=\"M0 0 L10 5 L0 10 Z\"/></marker></defs>\n";
  for (const auto& pn : panels) {
    const auto& pl = seg.planes[pn.plane];
    cv::rectangle(img, {pn.x - 1, pn.y - 1, pn.w + 2, pn.h + 2}, cv::Scalar(160, 160, 160), 1);
    const std::string title = titleOf(pn.plane);
    cv::putText(img, title, {pn.x, pn.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    s << "<text class=\"surface-title\" x=\"" << pn.x << "\" y=\"" << pn.y - 8 << "\" font-size=\"14\">" << title << "</text>\n";
    s << "<rect class=\"surface\" data-plane=\"" << pn.plane + 1 << "\" x=\"" << pn.x << "\" y=\"" << pn.y << "\" width=\"" << pn.w
      << "\" height=\"" << pn.h << "\" fill=\"none\" stroke=\"#a0a0a0\"/>\n";
    // Axes under the panel: the world directions of its right (u) and up (v) in the drawing.
    const int ax = pn.x + 4, ay = pn.y + pn.h + 26;
    const std::string right = worldAxis(pl.u), upward = worldAxis(pl.v);
    cv::arrowedLine(img, {ax, ay}, {ax + 28, ay}, cv::Scalar(0, 0, 0), 1, cv::LINE_AA, 0, 0.25);
    cv::arrowedLine(img, {ax, ay}, {ax, ay - 18}, cv::Scalar(0, 0, 0), 1, cv::LINE_AA, 0, 0.3);
    cv::putText(img, right, {ax + 32, ay + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, upward, {ax + 4, ay - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    s << "<g class=\"axes\" stroke=\"black\"><line x1=\"" << ax << "\" y1=\"" << ay << "\" x2=\"" << ax + 28 << "\" y2=\"" << ay
      << "\" marker-end=\"url(#arrow)\"/><line x1=\"" << ax << "\" y1=\"" << ay << "\" x2=\"" << ax << "\" y2=\"" << ay - 18
      << "\" marker-end=\"url(#arrow)\"/></g><text x=\"" << ax + 32 << "\" y=\"" << ay + 4 << "\" font-size=\"11\">" << right
      << "</text><text x=\"" << ax + 4 << "\" y=\"" << ay - 10 << "\" font-size=\"11\">" << upward << "</text>\n";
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
    std::vector<cv::Point2f> h, frame, clipped;
    std::vector<cv::Point2f> pts2(hulls[p].begin(), hulls[p].end());
    cv::convexHull(pts2, h);
    const auto& pn = panels[p];
    frame = {{float(pn.x), float(pn.y)}, {float(pn.x + pn.w), float(pn.y)}, {float(pn.x + pn.w), float(pn.y + pn.h)},
             {float(pn.x), float(pn.y + pn.h)}};
    // The extent is its points' 0.2-99.8 % range: the few beyond it must not spill over the frame and the title.
    if (cv::intersectConvexConvex(h, frame, clipped) <= 0 || clipped.size() < 3) continue;
    s << "<polygon fill=\"#e6e6e6\" stroke=\"none\" points=\"";
    for (const auto& q : clipped) s << std::lround(q.x) << ',' << std::lround(q.y) << ' ';
    s << "\"/>\n";
  }
  // Defect points in class colours on the PNG; in the SVG one group per defect: its outline and its label.
  std::map<int, int> clsOf;
  for (const auto& d : defects) clsOf[d.id] = d.cls;
  std::map<int, std::vector<cv::Point>> drawn;  // per defect: its points on its panel
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int id = (*in.instanceOf)[i];
    if (id < 0 || !clsOf.count(id)) continue;
    const int p = planeOfDefect[id];
    if (p < 0) continue;
    const auto& pn = panels[p];
    const auto q = toPanel(pn, pts[i].cast<double>());
    if (q.x < pn.x || q.y < pn.y || q.x > pn.x + pn.w || q.y > pn.y + pn.h) continue;  // beyond the surface's extent
    const auto c = classColour(clsOf[id]);
    cv::circle(img, cv::Point(int(q.x), int(q.y)), std::max(1, dot), cv::Scalar(c[2], c[1], c[0]), cv::FILLED);
    drawn[id].emplace_back(int(q.x), int(q.y));
  }
  // Labels: at the defect's upper right when free, else on rings around it (with a leader line), clear of the
  // labels placed before and inside the panel; where no place is free, at the upper right.
  std::vector<cv::Rect> placed;
  for (const auto& d : defects) {
    const int p = planeOfDefect[d.id];
    if (p < 0) continue;
    const auto& pn = panels[p];
    const cv::Rect frame(pn.x, pn.y, pn.w, pn.h);
    cv::Point2d q = toPanel(pn, d.centroid);
    q.x = std::clamp(q.x, double(pn.x), double(pn.x + pn.w));
    q.y = std::clamp(q.y, double(pn.y), double(pn.y + pn.h));
    const std::string label = std::to_string(d.id);
    int base = 0;
    const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base);
    auto boxAt = [&](cv::Point2d centre) {
      return cv::Rect(int(std::lround(centre.x - ts.width / 2.0)) - 2, int(std::lround(centre.y - ts.height / 2.0)) - 2,
                      ts.width + 4, ts.height + 4);
    };
    auto free = [&](const cv::Rect& r) {
      if ((r & frame) != r) return false;
      for (const auto& o : placed)
        if ((r & o).area() > 0) return false;
      return true;
    };
    cv::Rect box = boxAt({q.x + 6 + ts.width / 2.0, q.y - 6 - ts.height / 2.0});
    bool leader = false;
    if (!free(box)) {
      bool found = false;
      for (double r : {16.0, 26.0, 38.0, 54.0, 74.0, 100.0}) {
        for (int k = 0; k < 16 && !found; ++k) {
          const double a = -M_PI / 4 + k * M_PI / 8;
          const cv::Rect c = boxAt({q.x + r * std::cos(a), q.y - r * std::sin(a)});
          if (free(c)) box = c, found = true;
        }
        if (found) break;
      }
      leader = found;
    }
    placed.push_back(box);
    const cv::Point text(box.x + 2, box.y + 2 + ts.height);
    const auto c = classColour(d.cls);
    const std::string cls(kClasses[d.cls].name);
    s << "<g class=\"defect\" id=\"defect-" << d.id << "\" data-id=\"" << d.id << "\" data-class=\"" << cls << "\">\n";
    s << "<title>#" << d.id << " " << kClasses[d.cls].label << "</title>\n";
    // The outline of its drawn points (each a dot of the voxel's size), as one path with a hole rule.
    if (const auto it = drawn.find(d.id); it != drawn.end() && !it->second.empty()) {
      const cv::Rect bb = cv::boundingRect(it->second);
      const int pad = dot + 2;
      cv::Mat mask = cv::Mat::zeros(bb.height + 2 * pad, bb.width + 2 * pad, CV_8U);
      for (const auto& pt : it->second) cv::circle(mask, pt - bb.tl() + cv::Point(pad, pad), std::max(1, dot), 255, cv::FILLED);
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(mask, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
      s << "<path fill=\"" << hex(c) << "\" fill-opacity=\"0.8\" fill-rule=\"evenodd\" stroke=\"" << hex(c)
        << "\" stroke-width=\"0.5\" d=\"";
      for (auto& contour : contours) {
        std::vector<cv::Point> simple;
        cv::approxPolyDP(contour, simple, 0.7, true);
        for (std::size_t k = 0; k < simple.size(); ++k) {
          const cv::Point at = simple[k] + bb.tl() - cv::Point(pad, pad);
          s << (k ? " L" : "M") << at.x << ' ' << at.y;
        }
        s << " Z ";
      }
      s << "\"/>\n";
    }
    if (leader) {
      const cv::Point end(std::clamp(int(q.x), box.x, box.x + box.width), std::clamp(int(q.y), box.y, box.y + box.height));
      cv::line(img, cv::Point(int(q.x), int(q.y)), end, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
      s << "<line x1=\"" << int(q.x) << "\" y1=\"" << int(q.y) << "\" x2=\"" << end.x << "\" y2=\"" << end.y
        << "\" stroke=\"#5a5a5a\" stroke-width=\"1\"/>\n";
    }
    cv::putText(img, label, text, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    s << "<text class=\"label\" x=\"" << text.x << "\" y=\"" << text.y << "\" font-size=\"12\" data-box=\"" << box.x << ' '
      << box.y << ' ' << box.width << ' ' << box.height << "\">" << label << "</text>\n</g>\n";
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
