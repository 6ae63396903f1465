#pragma once
// Photometric least squares on the 8-DOF homography warp, solved by Ceres:
//   min_{H, a, b} sum_k (I(H r_k) - a T(r_k) - b)^2
// over template points r_k (reference coordinates) with the template gray
// levels T(r_k); the gain a and bias b absorb lighting changes. Image
// gradients come from central differences, sampled bilinearly.
//
// Robust mode (for frames with occluders) follows the least squares solve by
// two with Tukey's biweight, which leaves outliers no pull at all, scaled
// from the spread (MAD) of the residuals where each starts. Outliers come in
// patches: a point also drops out when the median residual of its 3 x 3
// neighbourhood is an outlier's, so that occluder pixels that happen to
// match the template do not drag the warp either (blockwise weights, as in
// Hager & Belhumeur's robust SSD tracking).
//
// Used twice: as the tracker's optional final refinement (one level, full
// resolution) and as the Lucas-Kanade baseline (a coarse-to-fine pyramid).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace invjac {

struct PhotometricOptions {
  int max_iterations = 15;         // Levenberg-Marquardt iterations per level
  int pyramid_levels = 1;          // 1: full resolution only
  int max_points = 4000;           // template pixels used per level (strided)
  double parameter_tolerance = 1e-8;
  bool robust = false;             // Tukey solves after least squares (see above)

  void validate() const;  // throws std::invalid_argument naming the bad field
};

class PhotometricAligner {
 public:
  // template_image: the template rectified to reference coordinates (pixel
  // (u, v) is reference point (u + 0.5, v + 0.5)), CV_32F or CV_8U.
  PhotometricAligner(const cv::Mat& template_image, const PhotometricOptions& options = {});

  // Refines H (reference -> image) on `image` (CV_8UC1 or CV_32FC1), coarse to
  // fine; returns the refined homography and, if asked, the total number of
  // solver iterations. A level whose solve fails keeps its start.
  Eigen::Matrix3d align(const cv::Mat& image, const Eigen::Matrix3d& H, int* iterations = nullptr) const;

 private:
  struct Level {
    double scale;                           // reference coordinates at this level = scale * full resolution
    std::vector<Eigen::Vector2d> points;    // level reference coordinates
    std::vector<double> values;             // template gray levels at the points
    int cols = 0, rows = 0;                 // the points' grid, in raster order
  };
  PhotometricOptions options_;
  std::vector<Level> levels_;
};

}  // namespace invjac
