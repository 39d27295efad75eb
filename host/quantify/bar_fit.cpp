#include "bar_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

#include "robust_stats.h"

namespace dm::quantify {

ProfileStack stackProfiles(std::span<const CrackProfile* const> profiles, double binPx) {
  ProfileStack st;
  std::map<long, std::vector<double>> bins;
  std::vector<double> windows;
  for (const CrackProfile* p : profiles) {
    if (p->s.empty()) continue;
    ++st.profiles;
    windows.push_back(p->windowPx);
    for (std::size_t i = 0; i < p->s.size(); ++i) bins[std::lround(p->s[i] / binPx)].push_back(p->v[i]);
  }
  st.windowPx = median(windows);
  const int full = std::max(1, st.profiles / 2);  // a bin most profiles reach
  for (auto& [k, vs] : bins) {
    if (static_cast<int>(vs.size()) < full) continue;
    std::sort(vs.begin(), vs.end());
    const std::size_t cut = vs.size() / 10;
    double sum = 0;
    for (std::size_t i = cut; i + cut < vs.size(); ++i) sum += vs[i];
    st.s.push_back(k * binPx);
    st.v.push_back(sum / (vs.size() - 2 * cut));
    st.n.push_back(static_cast<int>(vs.size() - 2 * cut));
  }
  return st;
}

namespace {

constexpr double kInvSqrt2 = 0.70710678118654752;
constexpr double kInvSqrt2Pi = 0.39894228040143268;

double Phi(double x) { return 0.5 * std::erfc(-x * kInvSqrt2); }
double phi(double x) { return kInvSqrt2Pi * std::exp(-0.5 * x * x); }

// Parameters: x0, w, C, sigma (the last left out when held).
struct Model {
  double x0, w, c, sigma;
  double at(double s) const { return 1 - c * (Phi((s - x0 + w / 2) / sigma) - Phi((s - x0 - w / 2) / sigma)); }
  // d v / d (x0, w, C, sigma)
  Eigen::Vector4d grad(double s) const {
    const double a = (s - x0 + w / 2) / sigma, b = (s - x0 - w / 2) / sigma;
    const double pa = phi(a), pb = phi(b);
    return {c * (pa - pb) / sigma, -c * (pa + pb) / (2 * sigma), -(Phi(a) - Phi(b)), c * (a * pa - b * pb) / sigma};
  }
};

struct Bounds {
  double wMax;
  void clamp(Model& m) const {
    m.x0 = std::clamp(m.x0, -3.0, 3.0);
    m.w = std::clamp(m.w, 0.05, wMax);
    m.c = std::clamp(m.c, 0.002, 1.5);
    m.sigma = std::clamp(m.sigma, 0.25, 4.0);
  }
};

struct Problem {
  std::vector<double> s, v, wt;  // samples in the fit's window, weights (profiles per bin, relative)
  bool hold = false;
  double cost(const Model& m) const {
    double c = 0;
    for (std::size_t i = 0; i < s.size(); ++i) c += wt[i] * std::pow(v[i] - m.at(s[i]), 2);
    return c;
  }
  int params() const { return hold ? 3 : 4; }
  Eigen::MatrixXd normal(const Model& m, Eigen::VectorXd& g) const {
    const int p = params();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(p, p);
    g = Eigen::VectorXd::Zero(p);
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Eigen::Vector4d j4 = m.grad(s[i]);
      const Eigen::VectorXd j = j4.head(p);
      A += wt[i] * j * j.transpose();
      g += wt[i] * j * (v[i] - m.at(s[i]));
    }
    return A;
  }
};

// Levenberg-Marquardt from one start.
Model solve(const Problem& pr, Model m, const Bounds& b) {
  b.clamp(m);
  double cost = pr.cost(m), lambda = 1e-3;
  for (int it = 0; it < 60; ++it) {
    Eigen::VectorXd g;
    Eigen::MatrixXd A = pr.normal(m, g);
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Eigen::MatrixXd Al = A;
      Al.diagonal() += lambda * A.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd d = Al.ldlt().solve(g);
      Model t = m;
      t.x0 += d[0], t.w += d[1], t.c += d[2];
      if (!pr.hold) t.sigma += d[3];
      b.clamp(t);
      const double ct = pr.cost(t);
      if (ct < cost) {
        const double gain = cost - ct;
        m = t, cost = ct, lambda = std::max(lambda / 4, 1e-7), improved = true;
        if (gain < 1e-10 * std::max(cost, 1e-12)) return m;
      } else {
        lambda *= 8;
      }
    }
    if (!improved) break;
  }
  return m;
}

// The fit of one model (blur held at `blur` when > 0).
std::optional<BarFit> fitOnce(const ProfileStack& st, double blur, double noise) {
  const double half = std::max(3.0, st.windowPx / 2 + 2);
  Problem pr;
  pr.hold = blur > 0;
  double nMean = 0;
  for (std::size_t i = 0; i < st.s.size(); ++i)
    if (std::abs(st.s[i]) <= half) pr.s.push_back(st.s[i]), pr.v.push_back(st.v[i]), pr.wt.push_back(st.n[i]), nMean += st.n[i];
  const int N = static_cast<int>(pr.s.size());
  if (N < 12) return std::nullopt;
  nMean /= N;
  for (double& w : pr.wt) w /= nMean;
  const double bin = N > 1 ? (pr.s.back() - pr.s.front()) / (N - 1) : 0.5;
  // Starts: the deficit and the depth at the centre, read as a wide bar (w = D / depth) and as a thin one.
  double D = 0, depth = 0;
  for (int i = 0; i < N; ++i) {
    D += (1 - pr.v[i]) * bin;
    if (std::abs(pr.s[i]) <= 1.0) depth = std::max(depth, 1 - pr.v[i]);
  }
  if (!(D > 0) || !(depth > 0)) return std::nullopt;
  const Bounds b{2 * half};
  const double s0 = pr.hold ? blur : 1.0;
  Model best{};
  double bestCost = INFINITY;
  for (double wStart : {D / depth, 0.5 * D / depth, 0.3}) {
    const Model start{0, wStart, D / std::max(wStart, 0.05), s0};
    const Model m = solve(pr, start, b);
    const double c = pr.cost(m);
    if (c < bestCost) bestCost = c, best = m;
  }
  if (!std::isfinite(bestCost)) return std::nullopt;
  // Covariance: the residual's scale (at least what the background noise predicts for a bin of n profiles), and
  // its correlation along the profile: the concrete's texture is blotchy over several pixels and the profiles
  // of a stretch share it, so the residuals count as N / (1 + 2 sum rho_k) independent samples (rho_k their
  // autocorrelation at lag k, summed while positive).
  const int p = pr.params();
  const double s2 = std::max(bestCost / std::max(1, N - p), 0.25 * noise * noise / nMean);
  std::vector<double> r(N);
  double r2 = 0;
  for (int i = 0; i < N; ++i) r[i] = pr.v[i] - best.at(pr.s[i]), r2 += r[i] * r[i];
  double tau = 1;
  for (int k = 1; k < N / 3 && r2 > 0; ++k) {
    double c = 0;
    for (int i = 0; i + k < N; ++i) c += r[i] * r[i + k];
    const double rho = c / r2;
    if (rho <= 0) break;
    tau += 2 * rho;
  }
  Eigen::VectorXd g;
  const Eigen::MatrixXd A = pr.normal(best, g);
  const Eigen::MatrixXd cov = A.ldlt().solve(Eigen::MatrixXd::Identity(p, p)) * s2 * std::max(tau, 1.0 / bin);
  if (!cov.allFinite() || cov.diagonal().minCoeff() < 0) return std::nullopt;
  BarFit f;
  f.x0 = best.x0, f.width = best.w, f.contrast = best.c, f.blur = best.sigma, f.blurHeld = pr.hold;
  f.widthSigma = std::sqrt(cov(1, 1));
  f.contrastSigma = std::sqrt(cov(2, 2));
  f.blurSigma = pr.hold ? 0 : std::sqrt(cov(3, 3));
  f.deficit = best.c * best.w;
  f.deficitSigma = std::sqrt(std::max(0.0, best.w * best.w * cov(2, 2) + best.c * best.c * cov(1, 1) + 2 * best.w * best.c * cov(1, 2)));
  // A fit that ends on a bound has no covariance worth the name: C and w there say nothing apart.
  if (best.c >= 1.49 || best.w <= 0.06 || (!pr.hold && (best.sigma <= 0.26 || best.sigma >= 3.99)))
    f.widthSigma = f.contrastSigma = INFINITY;
  return f;
}

}  // namespace

std::optional<BarFit> fitBar(const ProfileStack& st, double blur, double blurSigma, double noise) {
  auto f = fitOnce(st, blur, noise);
  if (!f || !(blur > 0) || !(blurSigma > 0)) return f;
  // The blur is known only so well, and a bar about as wide as the blur takes its width from it (the profile's
  // spread is the blur's and the bar's together): the widths fitted with the blur one sigma either side, half
  // their difference added to the width's sigma, and the contrast's with it.
  const auto lo = fitOnce(st, std::max(0.25, blur - blurSigma), noise), hi = fitOnce(st, blur + blurSigma, noise);
  if (!lo || !hi) {
    f->widthSigma = f->contrastSigma = INFINITY;
    return f;
  }
  const double dw = 0.5 * std::abs(lo->width - hi->width), dc = 0.5 * std::abs(lo->contrast - hi->contrast);
  f->widthBlurSigma = dw, f->contrastBlurSigma = dc;
  f->widthSigma = std::hypot(f->widthSigma, dw);
  f->contrastSigma = std::hypot(f->contrastSigma, dc);
  f->deficitSigma = std::hypot(f->deficitSigma, 0.5 * std::abs(lo->deficit - hi->deficit));
  return f;
}

}  // namespace dm::quantify
