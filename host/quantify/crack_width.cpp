#include "crack_width.h"

#include <spdlog/spdlog.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "robust_stats.h"

namespace dm::quantify {

namespace {

using Eigen::Vector3d;

constexpr double kCellMm = 5;       // fusion cells on the crack's surface
constexpr double kResolvedPx = 8;   // half-depth width of a profile that shows its crack's flat middle
constexpr int kMinResolved = 10;    // profiles for a crack's own contrast
constexpr double kMinCalibrationContrast = 0.3;

Vector3d toWorld(const geom::Pose& worldToCam, const Vector3d& pc) { return worldToCam.R.transpose() * (pc - worldToCam.t); }

// A crack's contrast where it is resolved: in every view, the profiles that the crack, as it runs, shows at least
// 8 px wide at half depth (chosen by the running median, not by each profile's own noisy width) and that show a
// flat middle; each one's middle deficit corrected for the blur's leak from the edges. The median over them.
CrackContrast contrastOf(const std::vector<CrackView>& views) {
  CrackContrast out;
  struct Resolved {
    Plateau pl;
    double deficit;
  };
  std::vector<Resolved> plateaus;
  for (const auto& v : views)
    for (const auto& p : v.m->profiles) {
      ++out.profiles;
      // Wide, and dark enough for a crack: a stretch at least 8 px wide at half depth whose deficit says a
      // contrast of 0.3 or more (a wider, fainter dip is the concrete's texture, not a crack to calibrate on).
      if (p.profile.fwhmAlongPx < kResolvedPx || p.profile.deficitAlongPx < kMinCalibrationContrast * p.profile.fwhmAlongPx)
        continue;
      // And within the crack's mask: a dark blob wider than the mask (a tie hole, a pore beside the crack) is not
      // the crack the detector drew.
      if (p.profile.fwhmPx > p.profile.maskPx + 2) continue;
      if (const auto pl = plateauOf(p.profile)) plateaus.push_back({*pl, p.profile.deficitPx});
    }
  if (plateaus.empty()) return out;
  std::vector<double> blur, c;
  for (const auto& r : plateaus) blur.push_back(r.pl.blurPx);
  out.blurPx = median(blur);
  for (const auto& r : plateaus) {
    const double ci = r.pl.depth / std::erf(r.pl.widthPx / (2 * std::sqrt(2.0) * out.blurPx));
    // A flat middle that is really there: the width it implies (D / C) is the width seen at half depth.
    if (ci > 0.03 && ci < 1.1 && r.pl.blurPx < 2.5 && std::abs(r.deficit / ci - r.pl.widthPx) <= 0.2 * r.pl.widthPx)
      c.push_back(ci);
  }
  if (c.empty()) return out;
  out.contrast = median(c);
  std::vector<double> dev;
  for (double x : c) dev.push_back(std::abs(x - out.contrast));
  // The median's error, and a floor for what the plateau does not see (texture in the crack, its variation).
  out.sigma = 1.4826 * median(dev) / std::sqrt(double(c.size())) + 0.03;
  out.shown = static_cast<int>(c.size()) >= kMinResolved && out.contrast > 0.05;
  out.contrast = std::min(out.contrast, 1.0);
  return out;
}

}  // namespace

WidthCalibration calibrateWidths(const std::vector<std::vector<CrackView>>& cracks, const CrackOptions&) {
  WidthCalibration c;
  c.cracks.resize(cracks.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t k = 0; k < cracks.size(); ++k) c.cracks[k] = contrastOf(cracks[k]);
  std::vector<double> shown, blurs;
  for (const auto& k : c.cracks)
    if (k.shown) shown.push_back(k.contrast), blurs.push_back(k.blurPx);
  c.blurMeasured = !blurs.empty();
  c.blurPx = median(blurs);
  c.cracksWithContrast = static_cast<int>(shown.size());
  if (!shown.empty()) {
    c.sceneContrast = median(shown);
    std::vector<double> dev;
    for (double x : shown) dev.push_back(std::abs(x - c.sceneContrast));
    // Few cracks say little about the spread: not less than what concrete cracks span, halved.
    c.sceneContrastSigma = std::max(shown.size() >= 5 ? 1.4826 * median(dev) : 0.15, 0.05);
  }
  return c;
}

namespace {

struct Sample {
  Vector3d point;
  double width, sigma;  // mm, random 1-sigma
  int view;
};

struct Plane {
  Vector3d origin, u, v;
};
Plane planeOf(const std::vector<Sample>& s) {
  Vector3d mean = Vector3d::Zero();
  for (const auto& x : s) mean += x.point;
  mean /= s.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& x : s) cov += (x.point - mean) * (x.point - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  return {mean, es.eigenvectors().col(2), es.eigenvectors().col(1)};
}

std::uint64_t cellKey(const Plane& pl, const Vector3d& p) {
  const auto i = static_cast<std::int64_t>(std::floor((p - pl.origin).dot(pl.u) / kCellMm)) + (1 << 20);
  const auto j = static_cast<std::int64_t>(std::floor((p - pl.origin).dot(pl.v) / kCellMm)) + (1 << 20);
  return static_cast<std::uint64_t>(i) << 32 | static_cast<std::uint64_t>(j);
}

struct Cell {
  double width = 0, var = 0;
  double i = 0, j = 0;  // grid position
};

// Per view, per cell: the median of its profiles (a pore or a tie hole beside the crack darkens a few of them)
// and the variance of that estimate (neighbouring profiles share texture: a third of them count as independent;
// the median's variance is pi/2 the mean's); the views of a cell fused by inverse variance.
std::vector<Cell> cellsOf(const std::vector<Sample>& samples, const Plane& pl, int onlyView) {
  struct Acc {
    std::vector<double> w;
    double sv = 0;
  };
  std::map<std::uint64_t, std::map<int, Acc>> acc;
  for (const auto& s : samples) {
    if (onlyView >= 0 && s.view != onlyView) continue;
    Acc& a = acc[cellKey(pl, s.point)][s.view];
    a.w.push_back(s.width), a.sv += s.sigma * s.sigma;
  }
  std::vector<Cell> cells;
  for (auto& [key, views] : acc) {
    double sw = 0, swx = 0;
    for (auto& [v, a] : views) {
      const double n = static_cast<double>(a.w.size());
      const double var = a.sv / n / std::max(1.0, n / 3.0) * (n >= 3 ? M_PI / 2 : 1.0);
      sw += 1 / var, swx += median(a.w) / var;
    }
    cells.push_back({swx / sw, 1 / sw, double(key >> 32), double(key & 0xffffffffu)});
  }
  return cells;
}

struct Summary {
  Measured mean, max;
  double limit = 0;
};

// The mean over the cells, a tenth trimmed at each end (what stays beside the crack in a few cells, a junction, a
// tie hole, does not make its mean); `cRel`: the contrast's relative 1-sigma, shared by every cell; `scaleRel`:
// the scale's.
Summary summarise(std::vector<Cell> cells, double cRel, double scaleRel) {
  Summary s;
  if (cells.empty()) return s;
  std::vector<double> sig;
  for (const auto& c : cells) sig.push_back(std::sqrt(c.var));
  std::vector<Cell> sorted = cells;
  std::sort(sorted.begin(), sorted.end(), [](const Cell& a, const Cell& b) { return a.width < b.width; });
  const std::size_t cut = sorted.size() / 10;
  double sum = 0, var = 0;
  for (std::size_t k = cut; k + cut < sorted.size(); ++k) sum += sorted[k].width, var += sorted[k].var;
  const double n = static_cast<double>(sorted.size() - 2 * cut);
  const double mean = sum / n, m = std::max(0.0, mean);
  // The cells' noise as the profiles' image noise predicts it misses what they share with the surface: the
  // texture under a window, a mask that sits off the crack. Their scatter shows it: the differences between
  // neighbouring cells (a crack's own slow change of width cancels there), robustly, and neighbours counted as
  // half independent. The mean's noise is the larger of the two.
  std::vector<double> diffs;
  for (std::size_t a = 0; a < cells.size(); ++a)
    for (std::size_t b = a + 1; b < cells.size(); ++b)
      if (std::hypot(cells[a].i - cells[b].i, cells[a].j - cells[b].j) <= 1.5) diffs.push_back(std::abs(cells[a].width - cells[b].width));
  const double cellScatter = diffs.size() >= 3 ? 1.4826 * median(diffs) / std::sqrt(2.0) : 0;
  const double rand = std::max(std::sqrt(var) / n, cellScatter / std::sqrt(std::max(1.0, n / 2)));
  s.mean = {m, 1.96 * std::sqrt(rand * rand + std::pow(m * cRel, 2) + std::pow(m * scaleRel, 2))};
  // Max: the cells' widths averaged over ~10 mm of crack, then their 90th percentile (the top tenth is left to
  // what is beside the crack, as for the mean).
  std::vector<std::pair<double, double>> smoothed;  // (width, variance)
  for (const auto& c : cells) {
    double w = 0, v = 0;
    int k = 0;
    for (const auto& d : cells)
      if (std::hypot(c.i - d.i, c.j - d.j) <= 1.0) w += d.width, v += d.var, ++k;
    smoothed.push_back({w / k, v / (k * k)});
  }
  std::sort(smoothed.begin(), smoothed.end());
  const auto& top = smoothed[static_cast<std::size_t>(0.9 * (smoothed.size() - 1))];
  const double mx = std::max(m, top.first);
  s.max = {mx, 1.96 * std::sqrt(top.second + std::pow(mx * cRel, 2) + std::pow(mx * scaleRel, 2))};
  // What a 10 mm stretch (two cells) must be to be told from nothing, by the larger of the two noises.
  s.limit = 2 * std::max(median(sig), cellScatter) / std::sqrt(2.0);
  // Under that, the images say "less than the limit": the interval reaches from 0 to it.
  if (m < s.limit) s.mean.uncertainty = std::max(s.mean.uncertainty, s.limit - m);
  return s;
}

}  // namespace

FusedWidth fuseWidth(const std::vector<CrackView>& views, const CrackContrast& own, const WidthCalibration& cal,
                     const CrackOptions& o) {
  FusedWidth f;
  // Its own contrast where its profiles show it; else the run's other cracks'; else the configured one.
  double c = 0, cSigma = 0;
  if (own.shown) {
    c = own.contrast, cSigma = own.sigma, f.contrastSource = "crack";
  } else if (cal.cracksWithContrast > 0) {
    c = cal.sceneContrast, cSigma = cal.sceneContrastSigma, f.contrastSource = "scene";
  } else {
    c = 1 - o.fallbackReflectance, cSigma = 0.25, f.contrastSource = "configured";
  }
  c = std::clamp(c, 0.05, 1.0);
  f.contrast = c;
  f.contrastSigma = cSigma;
  std::vector<Sample> samples;
  double scaleRel = 0;
  for (const auto& v : views) {
    const CrackMeasurement& m = *v.m;
    if (m.profiles.empty()) continue;
    ++f.views;
    const double depthRel = (o.depthSigmaBaseMm + o.depthSigmaRel * m.meanDepthMm) / std::max(1.0, m.meanDepthMm);
    scaleRel = std::max(scaleRel, std::hypot(0.01, depthRel));
    for (const auto& p : m.profiles)
      samples.push_back({toWorld(v.pose, p.point), p.profile.deficitPx / c * p.mmPerPx,
                         p.profile.deficitSigmaPx / c * p.mmPerPx, v.frame});
  }
  f.profiles = static_cast<int>(samples.size());
  if (samples.empty()) return f;
  const Plane pl = planeOf(samples);
  const auto cells = cellsOf(samples, pl, -1);
  f.cells = static_cast<int>(cells.size());
  {  // along the main direction: the cells of one 5 mm step (across a wide or curving crack) fused
    std::map<double, std::pair<double, double>> step;  // i -> (sum w/var, sum 1/var)
    for (const auto& c : cells) {
      auto& [sw, si] = step[c.i];
      sw += c.width / c.var, si += 1 / c.var;
    }
    for (const auto& [i, acc] : step)
      f.along.push_back({(i - (1 << 20) + 0.5) * kCellMm, std::max(0.0, acc.first / acc.second), 1.96 / std::sqrt(acc.second)});
  }
  if (!f.along.empty()) {
    const double first = f.along.front().atMm;
    for (auto& a : f.along) a.atMm -= first;
  }

  const double cRel = cSigma / c;
  const Summary s = summarise(cells, cRel, scaleRel);
  f.mean = s.mean;
  f.max = s.max;
  f.resolutionLimitMm = s.limit;
  f.belowResolution = f.mean.value < s.limit;
  for (const auto& v : views) {
    const auto own = cellsOf(samples, pl, v.frame);
    if (!own.empty()) f.perView[v.frame] = summarise(own, cRel, scaleRel).mean;
  }
  if (spdlog::should_log(spdlog::level::debug)) {
    std::vector<double> D, hw, fw, noise;
    double sumD = 0;
    for (const auto& v : views)
      for (const auto& p : v.m->profiles)
        D.push_back(p.profile.deficitPx), sumD += p.profile.deficitPx, hw.push_back(p.profile.windowPx),
            fw.push_back(p.profile.fwhmPx), noise.push_back(p.profile.noise);
    spdlog::debug("width: {} views, {} profiles, {} cells; contrast {:.3f} +- {:.3f} ({}; its own {:.3f} +- {:.3f}, blur "
                  "{:.2f} px); deficit median {:.3f} mean {:.3f} px, window {:.1f} px, fwhm {:.1f} px, noise {:.3f} "
                  "-> mean {:.3f} +- {:.3f} mm",
                  f.views, f.profiles, f.cells, c, cSigma, f.contrastSource, own.contrast, own.sigma, own.blurPx, median(D),
                  sumD / D.size(), median(hw), median(fw), median(noise), f.mean.value, f.mean.uncertainty);
  }
  return f;
}

}  // namespace dm::quantify
