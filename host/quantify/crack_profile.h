// One profile across a crack in one view, in linear light, and the model of what it shows. A crack of width w
// (px) whose interior reflects a fraction rho of the surface around it darkens the background B by the contrast
// C = 1 - rho over w, and the camera blurs that bar: in linear light, with Phi the normal CDF,
//   I(s) = B(s) (1 - C [Phi((s - x0 + w/2) / sigma) - Phi((s - x0 - w/2) / sigma)])
// for s across the crack (px) and sigma the optics' and the pixel's blur. The deficit integral
// D = Integral (B - I) / B ds = C w does not depend on the blur; C and w apart, and sigma, come from the model
// fitted to a stack of profiles (bar_fit.h). The mask says where to look (the window across the
// crack); the background and the crack's darkest line are found in the profile itself.
#pragma once
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace dm::quantify {

// Linear luminance of an 8-bit BGR image: the mean of the three channels through the transfer curve's
// inverse, interpolated bilinearly (in linear light) at any point, decoded where it is asked for.
struct LinearImage {
  LinearImage(const cv::Mat& bgr, const std::array<float, 256>& decode) : bgr_(&bgr), lut_(decode) {}
  float at(double x, double y) const;  // NaN outside the image
 private:
  float pixel(int x, int y) const {
    const cv::Vec3b& p = bgr_->at<cv::Vec3b>(y, x);
    return (lut_[p[0]] + lut_[p[1]] + lut_[p[2]]) * (1.0f / 3);
  }
  const cv::Mat* bgr_;
  std::array<float, 256> lut_;
};

struct CrackProfile {
  double deficitPx = 0;        // D = C w (px)
  double deficitSigmaPx = 0;   // its 1-sigma from the background's noise over the window and the background fit
  double noise = 0;            // background sigma per pixel, relative to the background
  double fwhmPx = 0;           // its full width at half its depth (px), from the profile alone
  double windowPx = 0;         // the deficit's window across the crack (px)
  double centroidPx = 0;       // the deficit's centroid in the window, from the centre (px): where the model sits
  // The half-depth width and the deficit as the crack runs: running medians over a dozen neighbouring profiles,
  // which say where the crack is wide without the noise of one profile.
  double fwhmAlongPx = 0, deficitAlongPx = 0;
  double maskPx = 0;           // the mask's edge-to-edge width along the normal (px)
  std::vector<float> s, v;     // samples (px from the centre, linear luminance / background), kept for fits
};

struct ProfileOptions {
  double step = 0.5;        // sample spacing (px)
  double blurMaxPx = 2.0;   // the widest blur expected when choosing windows (px); the plateaus measure the real one
  double flankPx = 8;       // background samples on each side beyond the window (px)
};

// The linear luminance along `normal` (unit, full-image px) through `centre`, far enough out for the widest
// crack the mask allows (`maskHalf`: the mask's larger half width there, px) and for background on both sides.
struct ProfileSamples {
  std::vector<double> s, v;  // position (px from `centre`) and linear luminance
  double maskHalf = 0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero(), normal = Eigen::Vector2d::Zero();
};
// nullopt where the profile leaves the image.
std::optional<ProfileSamples> sampleProfile(const LinearImage& image, const Eigen::Vector2d& centre,
                                            const Eigen::Vector2d& normal, double maskHalf,
                                            const ProfileOptions& options = {});
// Where along the profile the crack is darkest (px from the centre), within the mask give or take 3 px. Noisy
// on a faint crack: the caller smooths these along the crack before measuring at them.
double darkestOffset(const ProfileSamples& samples, const ProfileOptions& options = {});
// The profile measured over the window [lo, hi] (px from the samples' centre, around `offset`, the crack's
// centre): the background fitted on both flanks outside it, the deficit and its noise, the half-depth width.
// nullopt where either flank has no background. The window is the caller's and must not follow each profile's
// own darkness: a window drawn to dark texture takes it in (on a faint crack, by as much as the crack itself).
std::optional<CrackProfile> measureAt(const ProfileSamples& samples, double offset, double lo, double hi,
                                      const ProfileOptions& options = {});
// How far beyond a crack's edge its blurred image still reaches (px): three of the widest blur expected, and one.
double blurMarginPx(const ProfileOptions& options = {});

}  // namespace dm::quantify
