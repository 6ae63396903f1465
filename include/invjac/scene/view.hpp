#pragma once
// Views of a planar target through a pinhole camera: the homography from a
// pose, full-view rendering and a fast path that samples the intensities at
// chosen image points without rendering the whole view.
//
// Both go through the same per-point lookup (image point -> inverse
// homography -> texture; bilinear when magnified; when minified, trilinear
// mip-map taps along the pixel footprint's major axis, level chosen by its
// minor axis), so a rendered pixel and a sample at its centre are equal.
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/corners.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"

namespace invjac {

// H maps texture pixel coordinates to image pixel coordinates for target pose cMo.
Eigen::Matrix3d homographyFromPose(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cMo);

// Image projections of the target's 4 corners (TL, TR, BR, BL).
Corners projectCorners(const PinholeCamera& camera, const PlanarTarget& target, const Pose& cMo);

struct RenderOptions {
  float background = 128.0f;   // uniform background gray level
  cv::Mat background_image;    // if set (8-bit gray, camera size): used instead
  bool antialias = true;       // filtered (anisotropic trilinear) lookup when minified
  // The anisotropic filter's tap count jumps where the footprint's
  // anisotropy crosses an integer, e.g. between a fronto-parallel view
  // (1 tap) and one tilted by 1e-7 rad (2 taps): 0.4 gray levels RMS on a
  // lightly smoothed view. Servoing to a fronto-parallel goal needs views
  // continuous in the pose; this blends the two tap counts instead (same
  // result at integer anisotropy, so fronto-parallel views are unchanged).
  bool continuous_filter = false;
};

// A renderer for one target: owns the texture's mip-map pyramid so many views
// can be produced quickly. Thread-safe for concurrent const use.
class ViewRenderer {
 public:
  ViewRenderer(const PinholeCamera& camera, const PlanarTarget& target, RenderOptions options = {});

  const PinholeCamera& camera() const { return camera_; }
  const PlanarTarget& target() const { return target_; }

  // Full view, CV_32FC1 (gray levels 0..255, not rounded).
  cv::Mat renderFloat(const Pose& cMo) const;
  // The part of that view inside `region` (which must lie in the image),
  // the same values, at the cost of its pixels only.
  cv::Mat renderFloat(const Pose& cMo, const cv::Rect& region) const;
  // Full view, CV_8UC1 (rounded and saturated).
  cv::Mat render(const Pose& cMo) const;

  // Fast path: the intensities the rendered view would have at `points`
  // (image pixel coordinates), written to out (resized). Points outside the
  // image get `outside_value`.
  void sample(const Pose& cMo, const std::vector<Eigen::Vector2d>& points, Eigen::VectorXf& out,
              float outside_value = 128.0f) const;

 private:
  PinholeCamera camera_;
  PlanarTarget target_;
  RenderOptions options_;
  std::vector<cv::Mat> mipmap_;  // CV_32F levels, level 0 = texture
};

// Bilinear sample of a CV_32FC1 or CV_8UC1 image at (x, y) (pixel centres at
// integers). Returns false (and leaves *value untouched) when the point is
// outside [0, W-1] x [0, H-1].
bool sampleBilinear(const cv::Mat& image, double x, double y, float* value);

// Bilinear samples at many points; points outside get outside_value, and
// inside[k] (if given) tells which were inside.
void sampleBilinear(const cv::Mat& image, const std::vector<Eigen::Vector2d>& points, Eigen::VectorXf& out,
                    float outside_value = 128.0f, std::vector<bool>* inside = nullptr);

}  // namespace invjac
