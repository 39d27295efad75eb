#include "defects.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dm::synth {

using Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

double uniform(std::mt19937_64& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
double logUniform(std::mt19937_64& rng, double a, double b) { return std::exp(uniform(rng, std::log(a), std::log(b))); }
double normal(std::mt19937_64& rng, double sigma) { return std::normal_distribution<double>(0, sigma)(rng); }

bool insidePolygon(const std::vector<Vector2d>& poly, const Vector2d& q) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vector2d& a = poly[i];
    const Vector2d& b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

// A meandering walk of `length` mm from `start` with initial `heading` (rad), 4 mm steps: the heading drifts
// slowly (a gently curving crack) and each step zigzags about it without accumulating (a jagged edge).
std::vector<Vector2d> walk(std::mt19937_64& rng, Vector2d start, double heading, double length) {
  const double step = 4.0;
  std::vector<Vector2d> pts{start};
  double drift = 0;
  for (double s = 0; s < length; s += step) {
    drift = 0.9 * drift + normal(rng, 0.004);
    heading += drift;
    const double dir = heading + normal(rng, 0.25);
    start += step * Vector2d(std::cos(dir), std::sin(dir));
    pts.push_back(start);
  }
  return pts;
}

// Width profile along the polyline: a base width modulated along the crack, tapering at free ends.
std::vector<double> widthProfile(std::mt19937_64& rng, const std::vector<Vector2d>& pts, double w0, bool taperStart,
                                 bool taperEnd) {
  std::vector<double> arc{0};
  for (std::size_t i = 1; i < pts.size(); ++i) arc.push_back(arc.back() + (pts[i] - pts[i - 1]).norm());
  const double L = arc.back();
  const double lambda = uniform(rng, 80, 300), phase = uniform(rng, 0, 2 * kPi);
  std::vector<double> w;
  for (double s : arc) {
    double taper = 1;
    if (taperStart) taper = std::min(taper, s / (0.12 * L));
    if (taperEnd) taper = std::min(taper, (L - s) / (0.12 * L));
    taper = std::max(taper, 0.12);
    const double v = w0 * (0.65 + 0.35 * std::sin(2 * kPi * s / lambda + phase)) * taper;
    w.push_back(std::clamp(v, 0.1, 5.0));
  }
  return w;
}

Defect crack(int cls, std::vector<Vector2d> pts, std::vector<double> w, std::string shape) {
  Defect d;
  d.cls = cls;
  d.points = std::move(pts);
  d.widths = std::move(w);
  d.shape = std::move(shape);
  measure(d);
  return d;
}

// A crack through `c` along `heading`, growing both ways.
Defect crackThrough(std::mt19937_64& rng, Vector2d c, double heading, double length, double w0,
                    const std::string& shape) {
  auto fwd = walk(rng, c, heading, length / 2);
  auto back = walk(rng, c, heading + kPi, length / 2);
  std::reverse(back.begin(), back.end());
  back.pop_back();  // c is the first point of fwd
  back.insert(back.end(), fwd.begin(), fwd.end());
  auto w = widthProfile(rng, back, w0, true, true);
  return crack(0, std::move(back), std::move(w), shape);
}

std::vector<Defect> crackGroup(std::mt19937_64& rng, const std::string& kind, double length) {
  const double heading = uniform(rng, 0, kPi);
  const double w0 = logUniform(rng, 0.25, 4.0);
  std::vector<Defect> out;
  if (kind == "meander") {
    out.push_back(crackThrough(rng, Vector2d::Zero(), heading, length, w0, kind));
  } else if (kind == "x") {
    const double turn = uniform(rng, 50, 90) * kPi / 180 * (rng() % 2 ? 1 : -1);
    out.push_back(crackThrough(rng, Vector2d::Zero(), heading, length, w0, kind));
    out.push_back(crackThrough(rng, Vector2d::Zero(), heading + turn, length * uniform(rng, 0.6, 1.0),
                               logUniform(rng, 0.25, 4.0), kind));
  } else {  // "t" or "branch": the second crack starts on the first and heads away
    Defect a = crackThrough(rng, Vector2d::Zero(), heading, length, w0, kind);
    const std::size_t k = static_cast<std::size_t>(a.points.size() * uniform(rng, 0.3, 0.7));
    const Vector2d dir = (a.points[k + 1] - a.points[k - 1]).normalized();
    const double local = std::atan2(dir.y(), dir.x());
    const double angle = (kind == "t" ? uniform(rng, 65, 90) : uniform(rng, 22, 40)) * kPi / 180;
    const double side = rng() % 2 ? 1 : -1;
    auto pts = walk(rng, a.points[k], local + side * angle, length * uniform(rng, 0.35, 0.6));
    const double wb = kind == "t" ? logUniform(rng, 0.25, 4.0) : std::max(0.1, 0.5 * a.widths[k]);
    auto w = widthProfile(rng, pts, wb, false, true);
    out.push_back(std::move(a));
    out.push_back(crack(0, std::move(pts), std::move(w), kind));
  }
  return out;
}

// A star-shaped irregular polygon of exactly `area` mm², elongated `aspect` along `angle`.
Defect areaDefect(std::mt19937_64& rng, int cls, double area, double aspect, double angle, bool jagged,
                  const std::string& shape) {
  const int n = 72;
  double a[7], ph[7];
  for (int k = 2; k <= 6; ++k) {
    a[k] = uniform(rng, 0, 0.22 / (k - 1));
    ph[k] = uniform(rng, 0, 2 * kPi);
  }
  std::vector<Vector2d> pts;
  const double ca = std::cos(angle), sa = std::sin(angle);
  for (int i = 0; i < n; ++i) {
    const double th = 2 * kPi * i / n;
    double r = 1;
    for (int k = 2; k <= 6; ++k) r += a[k] * std::sin(k * th + ph[k]);
    if (jagged) r += uniform(rng, -0.06, 0.06);
    r = std::max(r, 0.35);
    const Vector2d p(aspect * r * std::cos(th), r * std::sin(th));
    pts.emplace_back(ca * p.x() - sa * p.y(), sa * p.x() + ca * p.y());
  }
  Defect d;
  d.cls = cls;
  d.points = std::move(pts);
  d.shape = shape;
  measure(d);
  const double scale = std::sqrt(area / d.area);
  for (auto& p : d.points) p *= scale;
  measure(d);
  return d;
}

const Scene::Band& pickBand(const Scene& scene, std::mt19937_64& rng, bool forCrack) {
  std::vector<double> weights;
  for (const auto& b : scene.inspected) {
    const double w = b.s1 - b.s0, h = b.t1 - b.t0;
    weights.push_back(forCrack && std::min(w, h) < 300 ? 0.0 : w * h);
  }
  std::discrete_distribution<std::size_t> pick(weights.begin(), weights.end());
  return scene.inspected[pick(rng)];
}

// Moves the group to a random place in the band where its boxes fit and overlap no placed defect and no opening
// of the surface (a crack across a duct would be measured over the hole, where nothing can see it).
bool place(std::vector<Defect>& group, const Scene::Band& band, const Surface& surface, const std::vector<Defect>& placed,
           std::mt19937_64& rng) {
  Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
  for (const auto& d : group) {
    lo = lo.cwiseMin(d.lo);
    hi = hi.cwiseMax(d.hi);
  }
  const Vector2d size = hi - lo;
  if (size.x() > band.s1 - band.s0 || size.y() > band.t1 - band.t0) return false;
  const double margin = 40;
  for (int attempt = 0; attempt < 60; ++attempt) {
    const Vector2d at(uniform(rng, band.s0, band.s1 - size.x()), uniform(rng, band.t0, band.t1 - size.y()));
    const Vector2d shift = at - lo;
    // The group's box, grown by the margin, overlaps the box [s0, s1] x [t0, t1].
    auto overlaps = [&](double s0, double t0, double s1, double t1) {
      return at.x() - margin < s1 && at.x() + size.x() + margin > s0 && at.y() - margin < t1 && at.y() + size.y() + margin > t0;
    };
    bool clear = true;
    for (const auto& o : surface.openings) clear = clear && !overlaps(o.s0, o.t0, o.s1, o.t1);
    for (const auto& p : placed)
      if (clear && p.surface == band.surface && overlaps(p.lo.x(), p.lo.y(), p.hi.x(), p.hi.y())) clear = false;
    if (!clear) continue;
    for (auto& d : group) {
      for (auto& q : d.points) q += shift;
      d.surface = band.surface;
      measure(d);
    }
    return true;
  }
  return false;
}

// Where q projects onto the segment a-b: its parameter in [0, 1] (0 for a degenerate segment).
double onSegment(const Vector2d& q, const Vector2d& a, const Vector2d& b) {
  const Vector2d seg = b - a;
  const double len2 = seg.squaredNorm();
  return len2 > 0 ? std::clamp((q - a).dot(seg) / len2, 0.0, 1.0) : 0.0;
}

}  // namespace

bool Defect::contains(const Vector2d& q) const {
  if (q.x() < lo.x() || q.y() < lo.y() || q.x() > hi.x() || q.y() > hi.y()) return false;
  if (!isCrack()) return insidePolygon(points, q);
  const std::size_t n = points.size();
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Vector2d seg = points[i + 1] - points[i];
    const double len2 = seg.squaredNorm();
    if (len2 <= 0) continue;
    const double tau = (q - points[i]).dot(seg) / len2;
    if ((i == 0 && tau < 0) || (i + 2 == n && tau > 1)) continue;  // no caps: the crack ends at its ends
    const double c = std::clamp(tau, 0.0, 1.0);
    const double w = widths[i] + c * (widths[i + 1] - widths[i]);
    if ((q - (points[i] + c * seg)).squaredNorm() <= 0.25 * w * w) return true;
  }
  return false;
}

double Defect::edgeDistance(const Vector2d& q) const {
  double best = 1e18;
  const std::size_t n = points.size();
  if (isCrack()) {
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double c = onSegment(q, points[i], points[i + 1]);
      const double w = widths[i] + c * (widths[i + 1] - widths[i]);
      best = std::min(best, (q - (points[i] + c * (points[i + 1] - points[i]))).norm() - 0.5 * w);
    }
    return best;
  }
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double c = onSegment(q, points[j], points[i]);
    best = std::min(best, (q - (points[j] + c * (points[i] - points[j]))).norm());
  }
  return best;
}

double Defect::reflectanceAt(const Vector2d& q) const {
  if (reflectance.size() != points.size() || points.empty()) return reflectance.empty() ? 0.3 : reflectance.front();
  double best = 1e18, value = reflectance.front();
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const double c = onSegment(q, points[i], points[i + 1]);
    const double d2 = (q - (points[i] + c * (points[i + 1] - points[i]))).squaredNorm();
    if (d2 < best) best = d2, value = reflectance[i] + c * (reflectance[i + 1] - reflectance[i]);
  }
  return value;
}

void measure(Defect& d) {
  d.lo = Vector2d(1e18, 1e18);
  d.hi = Vector2d(-1e18, -1e18);
  if (d.isCrack()) {
    if (d.points.size() < 2 || d.widths.size() != d.points.size())
      throw std::logic_error("crack needs >= 2 points with widths");
    d.length = d.area = 0;
    d.maxWidth = 0;
    for (std::size_t i = 0; i + 1 < d.points.size(); ++i) {
      const double len = (d.points[i + 1] - d.points[i]).norm();
      d.length += len;
      d.area += len * 0.5 * (d.widths[i] + d.widths[i + 1]);
    }
    for (std::size_t i = 0; i < d.points.size(); ++i) {
      d.maxWidth = std::max(d.maxWidth, d.widths[i]);
      const Vector2d r(0.5 * d.widths[i], 0.5 * d.widths[i]);
      d.lo = d.lo.cwiseMin(d.points[i] - r);
      d.hi = d.hi.cwiseMax(d.points[i] + r);
    }
    d.meanWidth = d.length > 0 ? d.area / d.length : 0;
    d.endToEnd = (d.points.back() - d.points.front()).norm();
  } else {
    double a = 0;
    for (std::size_t i = 0, j = d.points.size() - 1; i < d.points.size(); j = i++)
      a += d.points[j].x() * d.points[i].y() - d.points[i].x() * d.points[j].y();
    if (a < 0) std::reverse(d.points.begin(), d.points.end());
    d.area = 0.5 * std::abs(a);
    for (const auto& p : d.points) {
      d.lo = d.lo.cwiseMin(p);
      d.hi = d.hi.cwiseMax(p);
    }
  }
}

DefectPlan defaultPlan(const std::string& preset) {
  if (preset == "ci") return {1, 1, 1, 0, 1};
  if (preset == "diaphragm") return {4, 2, 1, 1, 2};
  return {6, 2, 2, 2, 2};  // abutment: 18 cracks + 16 area defects, about paper 000's 33
}

std::vector<Defect> generateDefects(const Scene& scene, const DefectPlan& plan, std::mt19937_64& rng) {
  std::vector<Defect> placed;
  int group = 0;
  auto addCracks = [&](const std::string& kind, int count) {
    for (int i = 0; i < count; ++i) {
      double length = uniform(rng, 250, 900);
      for (int attempt = 0; attempt < 40; ++attempt, length *= 0.9) {
        auto g = crackGroup(rng, kind, length);
        const Scene::Band& band = pickBand(scene, rng, true);
        if (!place(g, band, scene.surfaces[band.surface], placed, rng)) continue;
        for (auto& d : g) {
          d.group = g.size() > 1 ? group : -1;
          placed.push_back(std::move(d));
        }
        ++group;
        break;
      }
    }
  };
  addCracks("x", plan.crossings);
  addCracks("t", plan.tees);
  addCracks("branch", plan.branches);
  addCracks("meander", plan.meanders);
  for (int cls = 1; cls < 9; ++cls) {
    for (int i = 0; i < plan.areaPerClass; ++i) {
      for (int attempt = 0; attempt < 40; ++attempt) {
        const Scene::Band& band = pickBand(scene, rng, false);
        const double side = std::min(band.s1 - band.s0, band.t1 - band.t0);
        const double amax = std::min(1e6, 0.35 * side * side);
        // One in five is small (10 mm² up), the rest are the sizes an inspector records.
        const double area = uniform(rng, 0, 1) < 0.2 ? logUniform(rng, 10, std::min(2000.0, amax))
                                                     : logUniform(rng, std::min(2000.0, amax), amax);
        const bool vertical = std::abs(scene.surfaces[band.surface].v.y()) > 0.9;
        const bool streak = (cls == 6 || cls == 8) && vertical;
        const double aspect = streak ? uniform(rng, 0.2, 0.35) : uniform(rng, 0.55, 1.0);
        const double angle = streak ? 0.0 : uniform(rng, 0, kPi);
        std::vector<Defect> g{
            areaDefect(rng, cls, area, aspect, angle, cls == 2 || cls == 3 || cls == 5, streak ? "streak" : "blob")};
        if (!place(g, band, scene.surfaces[band.surface], placed, rng)) continue;
        placed.push_back(std::move(g[0]));
        break;
      }
    }
  }
  for (std::size_t i = 0; i < placed.size(); ++i) placed[i].id = static_cast<int>(i);
  return placed;
}

DefectIndex::DefectIndex(const Scene& scene, const std::vector<Defect>& defects, double cell, double margin) {
  grids_.resize(scene.surfaces.size());
  for (std::size_t s = 0; s < scene.surfaces.size(); ++s) {
    Grid& g = grids_[s];
    g.cell = cell;
    g.nx = static_cast<int>(std::ceil(scene.surfaces[s].width / cell)) + 1;
    g.ny = static_cast<int>(std::ceil(scene.surfaces[s].height / cell)) + 1;
    g.cells.resize(static_cast<std::size_t>(g.nx) * g.ny);
  }
  auto add = [&](int id, Grid& g, Vector2d lo, Vector2d hi) {
    // Clamped before the cast: a defect far off its surface (a hostile gt.json) must not overflow an int.
    auto at = [&](double v, int n) {
      return std::isfinite(v) ? static_cast<int>(std::clamp(std::floor(v / cell), -1.0, double(n))) : -1;
    };
    const int x0 = std::max(0, at(lo.x(), g.nx)), y0 = std::max(0, at(lo.y(), g.ny));
    const int x1 = std::min(g.nx - 1, at(hi.x(), g.nx)), y1 = std::min(g.ny - 1, at(hi.y(), g.ny));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        auto& c = g.cells[static_cast<std::size_t>(y) * g.nx + x];
        if (c.empty() || c.back() != id) c.push_back(id);
      }
  };
  for (std::size_t i = 0; i < defects.size(); ++i) {
    const Defect& d = defects[i];
    Grid& g = grids_[d.surface];
    const int id = static_cast<int>(i);
    if (!d.isCrack()) {
      add(id, g, d.lo - Vector2d::Constant(margin), d.hi + Vector2d::Constant(margin));
      continue;
    }
    for (std::size_t k = 0; k + 1 < d.points.size(); ++k) {
      const double grow = margin + 0.5 * std::max(d.widths[k], d.widths[k + 1]);
      add(id, g, d.points[k].cwiseMin(d.points[k + 1]) - Vector2d::Constant(grow),
          d.points[k].cwiseMax(d.points[k + 1]) + Vector2d::Constant(grow));
    }
  }
}

const std::vector<int>& DefectIndex::near(int surface, double s, double t) const {
  const Grid& g = grids_[surface];
  const int x = static_cast<int>(std::floor(s / g.cell)), y = static_cast<int>(std::floor(t / g.cell));
  if (x < 0 || y < 0 || x >= g.nx || y >= g.ny) return empty_;
  return g.cells[static_cast<std::size_t>(y) * g.nx + x];
}

}  // namespace dm::synth
