#include "crack_profile.h"

#include <algorithm>
#include <optional>
#include <cmath>
#include <numeric>

#include "robust_stats.h"

namespace dm::quantify {

namespace {

// Least-squares line a + b s through (s, v).
struct Line {
  double a = 0, b = 0;
};
Line fitLine(const std::vector<double>& s, const std::vector<double>& v) {
  Line l;
  const int n = static_cast<int>(s.size());
  if (n < 2) return l;
  double ms = 0, mv = 0;
  for (int i = 0; i < n; ++i) ms += s[i], mv += v[i];
  ms /= n, mv /= n;
  double sss = 0, ssv = 0;
  for (int i = 0; i < n; ++i) sss += (s[i] - ms) * (s[i] - ms), ssv += (s[i] - ms) * (v[i] - mv);
  l.b = sss > 0 ? ssv / sss : 0;
  l.a = mv - l.b * ms;
  return l;
}

}  // namespace

float LinearImage::at(double x, double y) const {
  const int W = bgr_->cols, H = bgr_->rows;
  if (!(x >= 0 && y >= 0 && x <= W - 1 && y <= H - 1)) return NAN;
  const int x0 = std::min(static_cast<int>(x), W - 2), y0 = std::min(static_cast<int>(y), H - 2);
  const double fx = x - x0, fy = y - y0;
  return static_cast<float>((pixel(x0, y0) * (1 - fx) + pixel(x0 + 1, y0) * fx) * (1 - fy) +
                            (pixel(x0, y0 + 1) * (1 - fx) + pixel(x0 + 1, y0 + 1) * fx) * fy);
}

namespace {

double farEdge(double maskHalf, const ProfileOptions& o) {
  const double search = maskHalf + 3;  // the crack's centre lies within the mask, give or take
  return search + maskHalf + blurMarginPx(o) + o.flankPx + 2;
}

// The background line through the samples within [lo, hi] of |s - at| on both sides (at least 4 each).
std::optional<Line> flankLine(const ProfileSamples& p, double width, double wl, double wh) {
  std::vector<double> fs, fv;
  int left = 0, right = 0;
  for (std::size_t i = 0; i < p.s.size(); ++i) {
    const double x = p.s[i];
    const bool l = x < wl && x >= wl - width, r = x > wh && x <= wh + width;
    if (!l && !r) continue;
    fs.push_back(x), fv.push_back(p.v[i]);
    (l ? left : right)++;
  }
  if (left < 4 || right < 4) return std::nullopt;
  const Line line = fitLine(fs, fv);
  if (!(line.a > 1e-4)) return std::nullopt;
  return line;
}

// Deficit relative to the line at every sample.
std::vector<double> deficits(const ProfileSamples& p, const Line& l) {
  std::vector<double> d(p.s.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = 1.0 - p.v[i] / std::max(1e-6, l.a + l.b * p.s[i]);
  return d;
}

double smoothAt(const std::vector<double>& d, int i, int half) {
  double sum = 0;
  int c = 0;
  for (int k = -half; k <= half; ++k)
    if (i + k >= 0 && i + k < static_cast<int>(d.size())) sum += d[i + k], ++c;
  return sum / std::max(1, c);
}

}  // namespace

std::optional<ProfileSamples> sampleProfile(const LinearImage& img, const Eigen::Vector2d& c0, const Eigen::Vector2d& n,
                                            double maskHalf, const ProfileOptions& o) {
  ProfileSamples p;
  p.maskHalf = maskHalf;
  p.centre = c0;
  p.normal = n;
  const int m = static_cast<int>(std::ceil(farEdge(maskHalf, o) / o.step));
  for (int k = -m; k <= m; ++k) {
    const double t = k * o.step;
    const float val = img.at(c0.x() + t * n.x(), c0.y() + t * n.y());
    if (!std::isfinite(val)) return std::nullopt;  // the profile leaves the image (or the window)
    p.s.push_back(t);
    p.v.push_back(val);
  }
  return p;
}

double darkestOffset(const ProfileSamples& p, const ProfileOptions& o) {
  const double R = p.s.back();
  const auto line = flankLine(p, o.flankPx, -(R - o.flankPx), R - o.flankPx);
  if (!line) return 0;
  const auto d = deficits(p, *line);
  const int half = std::max(1, static_cast<int>(std::lround(0.75 / o.step)));
  const double search = p.maskHalf + 3;
  int best = -1;
  double bestD = -1e9;
  for (int i = 0; i < static_cast<int>(d.size()); ++i) {
    if (std::abs(p.s[i]) > search) continue;
    const double v = smoothAt(d, i, half);
    if (v > bestD) bestD = v, best = i;
  }
  return best < 0 ? 0 : p.s[best];
}

namespace {

struct Flanked {
  std::vector<double> d;  // deficit per sample against the outer flanks' line
  double noise = 0;
};

std::optional<Flanked> againstOuter(const ProfileSamples& p, const ProfileOptions& o) {
  const double R = p.s.back();
  const auto outer = flankLine(p, o.flankPx, -(R - o.flankPx), R - o.flankPx);
  if (!outer) return std::nullopt;
  Flanked f{deficits(p, *outer), 0};
  // Noise: the outer flanks' spread around their line, robustly, relative to the background.
  std::vector<double> dev;
  for (std::size_t i = 0; i < f.d.size(); ++i)
    if (std::abs(p.s[i]) >= R - o.flankPx) dev.push_back(std::abs(f.d[i]));
  f.noise = std::max(1e-4, 1.4826 * median(dev));
  return f;
}

int indexAt(const ProfileSamples& p, double offset) {
  int c = 0;
  while (c + 1 < static_cast<int>(p.s.size()) && p.s[c + 1] <= offset) ++c;
  return c;
}

}  // namespace

// The crack's own centre on this profile, from `offset`: where a dip of about its width correlates best with
// the deficit, within 2 px (a matched filter: the best locator of a shape in white noise). The model is
// compared with the profile there; a centre off by a pixel would make the profile look wider than it is.
double matchedCentre(const ProfileSamples& p, const std::vector<double>& d, double offset, double sigma) {
  double best = 0, bestScore = -1e300;
  for (double x = -2; x <= 2 + 1e-9; x += 0.1) {
    double score = 0;
    for (std::size_t i = 0; i < d.size(); ++i) {
      const double u = (p.s[i] - offset - x) / sigma;
      if (std::abs(u) < 4) score += d[i] * std::exp(-0.5 * u * u);
    }
    if (score > bestScore) bestScore = score, best = x;
  }
  return best;
}

double blurMarginPx(const ProfileOptions& o) { return 2 * o.blurMaxPx + 1; }

std::optional<CrackProfile> measureAt(const ProfileSamples& p, double offset, double lo, double hi, const ProfileOptions& o) {
  const int N = static_cast<int>(p.s.size());
  const auto f = againstOuter(p, o);
  if (!f) return std::nullopt;
  const double wl = std::max(lo, p.s.front() + o.flankPx);
  const double wh = std::min(hi, p.s.back() - o.flankPx);
  if (!(wl < offset && offset < wh)) return std::nullopt;
  const auto line = flankLine(p, o.flankPx, wl, wh);
  if (!line) return std::nullopt;
  const auto d = deficits(p, *line);
  CrackProfile out;
  double D = 0;
  int inWindow = 0;
  for (int i = 0; i < N; ++i)
    if (p.s[i] >= wl && p.s[i] <= wh) D += d[i] * o.step, ++inWindow;
  const double windowPx = inWindow * o.step;
  out.deficitPx = D;
  out.noise = f->noise;
  // Independent pixels: about one per pixel of window; the background line's error spreads over the window.
  out.deficitSigmaPx = f->noise * std::sqrt(windowPx + windowPx * windowPx / (2 * o.flankPx));
  {  // full width at half the (smoothed) depth, counted in samples
    const int half = std::max(1, static_cast<int>(std::lround(0.75 / o.step))), c = indexAt(p, offset);
    const double peak = smoothAt(d, c, half);
    int a = c, b = c;
    while (a > 0 && smoothAt(d, a - 1, half) > 0.5 * peak) --a;
    while (b + 1 < N && smoothAt(d, b + 1, half) > 0.5 * peak) ++b;
    out.fwhmPx = peak > 2 * f->noise ? (b - a + 1) * o.step : 0;
  }
  out.windowPx = wh - wl;
  out.centroidPx = matchedCentre(p, d, offset, std::max(0.7, out.fwhmPx / 2.355));
  for (int i = 0; i < N; ++i)
    if (p.s[i] >= wl - o.flankPx && p.s[i] <= wh + o.flankPx) {
      out.s.push_back(static_cast<float>(p.s[i] - offset - out.centroidPx));
      out.v.push_back(static_cast<float>(1.0 - d[i]));
    }
  return out;
}

}  // namespace dm::quantify
