#include "crack_width.h"

#include <spdlog/spdlog.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "robust_stats.h"

namespace dm::quantify {

namespace {

using Eigen::Vector3d;

constexpr double kCellMm = 5;        // fusion cells on the crack's surface
constexpr int kMinResolved = 3;      // places (cells) resolved for a crack's own contrast
constexpr int kMinBlurStretches = 10; // wide stretches for the run's blur
constexpr double kMinCalibrationContrast = 0.3;
constexpr double kMinResolvedShare = 0.1;  // of the stretches a contrast says are resolvable, resolved

Vector3d toWorld(const geom::Pose& worldToCam, const Vector3d& pc) { return worldToCam.R.transpose() * (pc - worldToCam.t); }

std::uint64_t cellKey(const Vector3d& origin, const Vector3d& u, const Vector3d& v, const Vector3d& p) {
  const auto i = static_cast<std::int64_t>(std::floor((p - origin).dot(u) / kCellMm)) + (1 << 20);
  const auto j = static_cast<std::int64_t>(std::floor((p - origin).dot(v) / kCellMm)) + (1 << 20);
  return static_cast<std::uint64_t>(i) << 32 | static_cast<std::uint64_t>(j);
}

// The crack's profiles grouped per view and cell of its plane (the plane of all its profiles' centres), each
// group stacked and fitted with the blur free.
CrackContrast stretchesOf(const std::vector<CrackView>& views) {
  CrackContrast out;
  std::vector<Vector3d> pts;
  for (const auto& v : views)
    for (const auto& p : v.m->profiles) pts.push_back(toWorld(v.pose, p.point));
  out.profiles = static_cast<int>(pts.size());
  if (pts.empty()) return out;
  Vector3d mean = Vector3d::Zero();
  for (const auto& x : pts) mean += x;
  mean /= pts.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& x : pts) cov += (x - mean) * (x - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  out.origin = mean, out.u = es.eigenvectors().col(2), out.v = es.eigenvectors().col(1);
  std::map<std::pair<int, std::uint64_t>, std::vector<const ViewProfile*>> groups;
  std::size_t k = 0;
  for (std::size_t vi = 0; vi < views.size(); ++vi)
    for (const auto& p : views[vi].m->profiles) groups[{int(vi), cellKey(out.origin, out.u, out.v, pts[k++])}].push_back(&p);
  for (const auto& [key, ps] : groups) {
    Stretch st;
    st.view = key.first, st.cell = key.second, st.profiles = static_cast<int>(ps.size());
    std::vector<const CrackProfile*> prof;
    std::vector<double> deficits;
    double sv = 0;
    for (const ViewProfile* p : ps) {
      st.mmPerPx += p->mmPerPx, st.noise += p->profile.noise;
      prof.push_back(&p->profile), deficits.push_back(p->profile.deficitPx);
      sv += p->profile.deficitSigmaPx * p->profile.deficitSigmaPx;
    }
    const double n = static_cast<double>(ps.size());
    st.mmPerPx /= n, st.noise /= n;
    st.deficitMedian = median(deficits);
    // Neighbouring profiles share texture: a third of them count as independent; a median's variance is pi/2 a mean's.
    st.deficitSigma = std::sqrt(sv / n / std::max(1.0, n / 3.0) * (n >= 3 ? M_PI / 2 : 1.0));
    st.stack = stackProfiles(prof);
    st.fit = fitBar(st.stack, 0, 0, st.noise);
    out.stretches.push_back(std::move(st));
  }
  return out;
}

// A stretch whose fit shows C and w apart, dark enough to be a crack: a wide faint dip (C under 0.3) is the
// concrete's blotchy texture around a thin crack as often as a crack, and calibrates nothing.
// And at least two blurs wide: a narrower bar's shape is the blur's, and the texture around a thin crack widens
// it as easily as a wider crack would (its fit looks sure of itself, sharing that texture with its neighbours).
// With the blur not held (no run blur measured), wide enough for its edges to show the blur too.
bool calibrates(const Stretch& st) {
  if (!(st.fit && st.fit->resolved() && st.fit->contrast >= kMinCalibrationContrast && st.fit->contrast < 1.2)) return false;
  if (st.fit->blurHeld) return st.fit->width >= 2 * st.fit->blur;
  return st.fit->width >= 2.5 * st.fit->blur && st.fit->blurSigma < 0.15 * st.fit->blur;
}

// Refit with the run's blur held, then the crack's contrast from the places (cells) where C and w are apart, each
// the median of its views' stretches there (a dark spot on a thin crack, a pore or a tie hole, seen in three views
// is one place, not three resolved stretches): their median, its error from their spread and a floor for what the
// fits do not see (the crack's own variation).
void contrastOf(CrackContrast& c, double blur, double blurSigma) {
  std::map<std::uint64_t, std::vector<double>> byCell;
  std::vector<double> blurPart;
  for (auto& st : c.stretches) {
    if (blur > 0) st.fit = fitBar(st.stack, blur, blurSigma, st.noise);
    if (calibrates(st)) byCell[st.cell].push_back(st.fit->contrast), blurPart.push_back(st.fit->contrastBlurSigma);
  }
  std::vector<double> cs;
  for (const auto& [cell, v] : byCell) cs.push_back(median(v));
  c.resolved = static_cast<int>(cs.size());
  if (cs.empty()) return;
  c.contrast = std::min(median(cs), 1.0);
  std::vector<double> dev;
  for (double x : cs) dev.push_back(std::abs(x - c.contrast));
  // The blur's part is shared by every stretch: it stays whole.
  c.sigma = std::hypot(1.4826 * median(dev) / std::sqrt(double(cs.size())) + 0.03, median(blurPart));
  // Is the crack that contrast says it is? At contrast C a stretch of deficit D is D / C px wide, and one three
  // blurs wide shows C and w apart as surely as the resolved ones did. A faint wide dip of texture beside a
  // thin dark crack, resolved at a few places, claims a low contrast under which most of the crack is wide,
  // and almost none of it resolves: such a claim is not believed, nor its stretches' own contrasts. Held to
  // the run's measured blur: with the blur free a stretch must also show the blur, and far fewer do.
  if (blur > 0) {
    for (const auto& st : c.stretches)
      if (st.deficitMedian >= 3 * blur * c.contrast) ++c.resolvable, c.resolvableResolved += calibrates(st);
    c.consistent = c.resolvableResolved >= kMinResolvedShare * c.resolvable;
  }
  c.shown = c.consistent && c.resolved >= kMinResolved && c.contrast > 0.05;
}

}  // namespace

WidthCalibration calibrateWidths(const std::vector<std::vector<CrackView>>& cracks, const CrackOptions&) {
  WidthCalibration c;
  c.cracks.resize(cracks.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t k = 0; k < cracks.size(); ++k) c.cracks[k] = stretchesOf(cracks[k]);
  // The camera's blur: where a stretch is wide enough against it for its edges to show it (w >= 2.5 sigma, sigma
  // known to 15 %), over every crack of the run.
  std::vector<double> blurs;
  for (const auto& k : c.cracks)
    for (const auto& st : k.stretches)
      if (calibrates(st))
        blurs.push_back(st.fit->blur);
  c.blurStretches = static_cast<int>(blurs.size());
  c.blurMeasured = c.blurStretches >= kMinBlurStretches;
  c.blurPx = c.blurMeasured ? median(blurs) : 0;
  // How well: the spread of the stretches' blurs (views at other distances, the profile's angle to the pixel
  // grid), at least a tenth of it.
  std::vector<double> dev;
  for (double b : blurs) dev.push_back(std::abs(b - c.blurPx));
  c.blurSigmaPx = c.blurMeasured ? std::max(1.4826 * median(dev), 0.1 * c.blurPx) : 0;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t k = 0; k < cracks.size(); ++k) contrastOf(c.cracks[k], c.blurPx, c.blurSigmaPx);
  std::vector<double> shown;
  for (const auto& k : c.cracks)
    if (k.shown) shown.push_back(k.contrast);
  c.cracksWithContrast = static_cast<int>(shown.size());
  if (!shown.empty()) {
    c.sceneContrast = median(shown);
    std::vector<double> dev;
    for (double x : shown) dev.push_back(std::abs(x - c.sceneContrast));
    // Cracks of one structure differ (their depth, moisture, dust): their spread is the uncertainty of one crack's
    // contrast taken from the others; few cracks do not show it, and then it is what concrete cracks span.
    c.sceneContrastSigma = std::max(shown.size() >= 5 ? 1.4826 * median(dev) : 0.25, 0.05);
  }
  return c;
}

namespace {

struct Cell {
  double width = 0, var = 0, sharedRel = 0;  // mm, its random variance, the relative error it shares with the crack
  double i = 0, j = 0;                       // grid position
};

// Per view and cell, a stretch's width (fuseWidth); the views of a cell fused by inverse variance.
struct StretchWidth {
  int view;
  std::uint64_t cell;
  double width, var, sharedRel;
};
std::vector<Cell> cellsOf(const std::vector<StretchWidth>& ws, int onlyView) {
  struct Acc {
    double sw = 0, swx = 0, sws = 0;
  };
  std::map<std::uint64_t, Acc> acc;
  for (const auto& w : ws) {
    if (onlyView >= 0 && w.view != onlyView) continue;
    Acc& a = acc[w.cell];
    a.sw += 1 / w.var, a.swx += w.width / w.var, a.sws += w.sharedRel / w.var;
  }
  std::vector<Cell> cells;
  for (const auto& [key, a] : acc) cells.push_back({a.swx / a.sw, 1 / a.sw, a.sws / a.sw, double(key >> 32), double(key & 0xffffffffu)});
  return cells;
}

// Each stretch's width: its profiles' median deficit over the contrast `c` (1-sigma `cSigma`; the window's
// deficit, not the fit's C w: a model centred where the profile is darkest takes in dark texture beside a thin
// crack, and came out 10-40 % higher). Where the stretch resolves its own contrast, that one and the crack's
// weighed by their variances: a stretch that shows C and w apart needs nothing from the rest of the crack.
std::vector<StretchWidth> stretchWidths(const CrackContrast& crack, double c, double cSigma) {
  std::vector<StretchWidth> ws;
  for (const auto& st : crack.stretches) {
    const double D = st.deficitMedian, sD = st.deficitSigma;
    double lambda = 0, cLocal = c, sLocal = INFINITY, sBlur = 0;
    if (crack.consistent && calibrates(st)) {
      cLocal = st.fit->contrast, sLocal = std::max(st.fit->contrastSigma, st.fit->contrast * st.fit->widthSigma / st.fit->width);
      sBlur = std::min(st.fit->contrastBlurSigma, sLocal);
      lambda = (1 / (sLocal * sLocal)) / (1 / (sLocal * sLocal) + 1 / (cSigma * cSigma));
    }
    const double cUsed = std::clamp(lambda * cLocal + (1 - lambda) * c, 0.05, 1.2);
    const double w = D / cUsed * st.mmPerPx;
    // The local contrast's error is the stretch's own but for the blur's part, which every stretch shares.
    const double ownPart = lambda > 0 ? std::sqrt(sLocal * sLocal - sBlur * sBlur) : 0.0;
    const double rand = std::hypot(sD / cUsed, lambda * ownPart * D / (cUsed * cUsed)) * st.mmPerPx;
    ws.push_back({st.view, st.cell, w, std::max(rand * rand, 1e-12), std::hypot((1 - lambda) * cSigma, lambda * sBlur) / cUsed});
  }
  return ws;
}

struct Summary {
  Measured mean;
  double limit = 0;
  double sharedRel = 0;  // the contrast's relative 1-sigma, shared by every cell
};

// The mean over the cells, a tenth trimmed at each end (what stays beside the crack in a few cells, a junction, a
// tie hole, does not make its mean). Each cell's `sharedRel` (the contrast's relative 1-sigma where the crack's
// contrast made its width) is shared by the cells, so it adds up rather than averaging away; `scaleRel`: the
// scale's.
Summary summarise(std::vector<Cell> cells, double scaleRel) {
  Summary s;
  if (cells.empty()) return s;
  std::vector<double> sig;
  for (const auto& c : cells) sig.push_back(std::sqrt(c.var));
  std::vector<Cell> sorted = cells;
  std::sort(sorted.begin(), sorted.end(), [](const Cell& a, const Cell& b) { return a.width < b.width; });
  const std::size_t cut = sorted.size() / 10;
  double sum = 0, var = 0, shared = 0;
  for (std::size_t k = cut; k + cut < sorted.size(); ++k)
    sum += sorted[k].width, var += sorted[k].var, shared += std::max(0.0, sorted[k].width) * sorted[k].sharedRel;
  const double n = static_cast<double>(sorted.size() - 2 * cut);
  const double mean = sum / n, m = std::max(0.0, mean);
  shared /= n;  // mm
  const double cRel = m > 0 ? shared / m : 0;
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
  s.mean = {m, 1.96 * std::sqrt(rand * rand + shared * shared + std::pow(m * scaleRel, 2))};
  s.sharedRel = cRel;
  // What a 10 mm stretch (two cells) must be to be told from nothing, by the larger of the two noises.
  s.limit = 2 * std::max(median(sig), cellScatter) / std::sqrt(2.0);
  // Under that, the images say "less than the limit": the interval reaches from 0 to it.
  if (m < s.limit) s.mean.uncertainty = std::max(s.mean.uncertainty, s.limit - m);
  return s;
}

}  // namespace

// A step's width is noisy (texture under
// the windows, a mask off the crack, a view's own error), and the 90th percentile of noisy steps is the noise's as
// much as the crack's. So each step is averaged over 35 mm of crack (three steps either side), and shrunk towards
// the crack's mean `mean` by the share of the averaged steps' spread that is the crack's own (their variance less
// the noise's; the noise from the differences between neighbouring steps, which a crack's slow change of width
// leaves alone): the best guess of each stretch's width, widest where the crack is. The max is the 90th
// percentile of those; its interval the shrunk step's noise, the contrast's shared part and the scale's.
Measured maxWidthAlong(const std::vector<WidthStep>& steps, double mean, double sharedRel, double scaleRel) {
  constexpr double kHalfWindowSteps = 3;
  const std::size_t n = steps.size();
  if (n == 0) return {mean, 0};
  std::vector<double> diffs, fitVar;
  for (std::size_t k = 0; k < n; ++k) {
    fitVar.push_back(steps[k].var);
    if (k > 0 && steps[k].i - steps[k - 1].i == 1) diffs.push_back(std::abs(steps[k].width - steps[k - 1].width));
  }
  // Per step: the noise's variance, the larger of what neighbours' differences show and what the fits say.
  const double noiseVar = std::max(diffs.size() >= 3 ? std::pow(1.4826 * median(diffs), 2) / 2 : 0.0, median(fitVar));
  std::vector<double> avg(n), avgVar(n);
  double sum = 0, sum2 = 0, meanVar = 0;
  for (std::size_t k = 0; k < n; ++k) {
    double w = 0;
    int cnt = 0;
    for (const auto& st : steps)
      if (std::abs(st.i - steps[k].i) <= kHalfWindowSteps) w += st.width, ++cnt;
    avg[k] = w / cnt, avgVar[k] = noiseVar / cnt;
    sum += avg[k], sum2 += avg[k] * avg[k], meanVar += avgVar[k];
  }
  const double spread = n > 1 ? (sum2 - sum * sum / n) / (n - 1) : 0.0;
  const double own = std::max(0.0, spread - meanVar / n);  // the crack's own variance of width over 35 mm stretches
  std::vector<std::pair<double, double>> guess;            // (width, variance)
  for (std::size_t k = 0; k < n; ++k) {
    const double r = own + avgVar[k] > 0 ? own / (own + avgVar[k]) : 0.0;
    guess.push_back({mean + r * (avg[k] - mean), r * avgVar[k] + std::pow(1 - r, 2) * noiseVar / n});
  }
  std::sort(guess.begin(), guess.end());
  const auto& top = guess[static_cast<std::size_t>(0.9 * (n - 1))];
  const double mx = std::max({mean, top.first, 0.0});
  return {mx, 1.96 * std::sqrt(top.second + std::pow(mx * sharedRel, 2) + std::pow(mx * scaleRel, 2))};
}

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
  double scaleRel = 0;
  for (const auto& v : views) {
    const CrackMeasurement& m = *v.m;
    if (m.profiles.empty()) continue;
    ++f.views;
    f.profiles += static_cast<int>(m.profiles.size());
    const double depthRel = (o.depthSigmaBaseMm + o.depthSigmaRel * m.meanDepthMm) / std::max(1.0, m.meanDepthMm);
    scaleRel = std::max(scaleRel, std::hypot(0.01, depthRel));
  }
  const std::vector<StretchWidth> ws = stretchWidths(own, c, cSigma);
  if (ws.empty()) return f;
  const auto cells = cellsOf(ws, -1);
  f.cells = static_cast<int>(cells.size());
  std::vector<WidthStep> steps;
  {  // along the main direction: the cells of one 5 mm step (across a wide or curving crack) fused
    std::map<double, std::pair<double, double>> step;  // i -> (sum w/var, sum 1/var)
    for (const auto& c : cells) {
      auto& [sw, si] = step[c.i];
      sw += c.width / c.var, si += 1 / c.var;
    }
    for (const auto& [i, acc] : step) {
      steps.push_back({i, acc.first / acc.second, 1 / acc.second});
      f.along.push_back({(i - (1 << 20) + 0.5) * kCellMm, std::max(0.0, acc.first / acc.second), 1.96 / std::sqrt(acc.second)});
    }
  }
  if (!f.along.empty()) {
    const double first = f.along.front().atMm;
    for (auto& a : f.along) a.atMm -= first;
  }

  const Summary s = summarise(cells, scaleRel);
  f.mean = s.mean;
  f.max = maxWidthAlong(steps, s.mean.value, s.sharedRel, scaleRel);
  // Under the limit the images say "less than the limit", for the widest stretch as for the mean.
  if (f.max.value < s.limit) f.max.uncertainty = std::max(f.max.uncertainty, s.limit - f.max.value);
  f.resolutionLimitMm = s.limit;
  f.belowResolution = f.mean.value < s.limit;
  for (std::size_t vi = 0; vi < views.size(); ++vi) {
    const auto mine = cellsOf(ws, static_cast<int>(vi));
    if (!mine.empty()) f.perView[views[vi].frame] = summarise(mine, scaleRel).mean;
  }
  if (spdlog::should_log(spdlog::level::debug)) {
    std::vector<double> D, hw, fw, noise;
    double sumD = 0;
    for (const auto& v : views)
      for (const auto& p : v.m->profiles)
        D.push_back(p.profile.deficitPx), sumD += p.profile.deficitPx, hw.push_back(p.profile.windowPx),
            fw.push_back(p.profile.fwhmPx), noise.push_back(p.profile.noise);
    spdlog::debug("width: {} views, {} profiles, {} cells; contrast {:.3f} +- {:.3f} ({}; its own {:.3f} +- {:.3f}, resolved at {} places of {} "
                  "stretches, blur {:.2f} +- {:.2f} px); deficit median {:.3f} mean {:.3f} px, window {:.1f} px, fwhm {:.1f} px, noise {:.3f} "
                  "-> mean {:.3f} +- {:.3f} mm",
                  f.views, f.profiles, f.cells, c, cSigma, f.contrastSource, own.contrast, own.sigma, own.resolved, own.stretches.size(), cal.blurPx, cal.blurSigmaPx, median(D),
                  sumD / D.size(), median(hw), median(fw), median(noise), f.mean.value, f.mean.uncertainty);
  }
  return f;
}

}  // namespace dm::quantify
