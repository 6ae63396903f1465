#pragma once
// Intensities of a Gaussian-smoothed view at chosen image points, computed
// straight from the texture instead of rendering and smoothing a whole view.
//
// The smoothed view a camera sees at image point p is, to first order, the
// texture filtered by the image Gaussian mapped through the local affine
// approximation A = d(u, v)/d(x, y) of the inverse homography: a Gaussian of
// covariance A Σ Aᵀ in texture space. The sampler keeps a Gaussian scale
// space of the texture (quarter-octave steps, padded with the background so
// kernels that straddle the target's edge mix in the background as a view
// would) and evaluates that anisotropic Gaussian with a few isotropic taps
// along its major axis, interpolating between scale levels. Σ also holds
// what ViewRenderer + GaussianBlur + bilinear sampling add beyond the
// Gaussian: the renderer's pixel filter and the bilinear read between pixel
// centres. The result agrees with ViewRenderer → GaussianBlur → bilinear
// sampling to a tolerance measured in tests/scene/test_point_sampler.cpp.
// Near the image border GaussianBlur repeats the edge pixels
// (BORDER_REPLICATE): the sampler models that as the Gaussian over the
// unbounded view, minus its tails past the edges, plus the tails' mass on
// the edge pixels (each tail a Gaussian of the truncated normal's moments).
// Cost: a few dozen texture taps per point, whatever the view size (up to
// 9 times that within ~4 sigma of a corner).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"

namespace invjac {

class SmoothedPointSampler {
 public:
  // min_texture_sigma: the smallest texture-space standard deviation (in
  // texels) the caller will ask for; below ~1.5 texels the texture is
  // upsampled (bilinearly, as the renderer magnifies) so the scale space
  // reaches it. Throws std::invalid_argument for a non-finite background or
  // a non-positive min_texture_sigma. model_border = false reads the
  // smoothed unbounded view even near the image border (the sampler before
  // the border model; kept to measure what the model brings).
  SmoothedPointSampler(const PinholeCamera& camera, const PlanarTarget& target, float background = 128.0f,
                       double min_texture_sigma = 1.5, bool model_border = true);

  const PinholeCamera& camera() const { return camera_; }

  // out[k] ≈ bilinear sample at points[k] of GaussianBlur(render(cMo), sigma_px).
  // Points outside the image get outside_value. Thread-safe (const).
  void sample(const Pose& cMo, const std::vector<Eigen::Vector2d>& points, double sigma_px, Eigen::VectorXf& out,
              float outside_value = 128.0f) const;

  // The texture-space standard deviation (texels) of the image Gaussian
  // sigma_px at image point p for pose cMo (smallest axis): what
  // min_texture_sigma must not exceed.
  static double textureSigma(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cMo,
                             const Eigen::Vector2d& p, double sigma_px);

  struct Level {
    cv::Mat image;        // CV_32F, texture area plus `pad` texels of background on each side
    int pad = 0;          // in this level's texels
    int step = 1;         // decimation, base texels per level texel
    double variance = 0;  // blur of the level as read bilinearly, base texels²
  };

 private:
  float isotropic(double u, double v, double variance) const;
  // The view (g: image -> texture, row-major) smoothed by an axis-aligned
  // image Gaussian of variances (vx, vy) at (x, y), the pixel filter added.
  float gaussian(const double* g, double x, double y, double vx, double vy) const;
  float readLevel(const Level& level, double u, double v) const;

  PinholeCamera camera_;
  float background_;
  bool border_ = true;
  int upsample_ = 1;            // base texels per texture texel
  double base_w_ = 0, base_h_ = 0;
  Eigen::Matrix3d texture_to_plane_;  // texture texels -> plane metres
  Level raw_;                   // the (upsampled) texture itself, read bilinearly
  std::vector<Level> levels_;   // increasing blur
};

}  // namespace invjac
