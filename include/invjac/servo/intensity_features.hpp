#pragma once
// Gray levels at a fixed set of pixels of a smoothed view: the features of
// the intensity laws (J⊕ on intensities and photometric servoing).
//
// The pixels form a grid over the target's region in the desired view, so
// at the goal every sample sees texture. Views are rendered by a
// reduced-resolution copy of the scenario's camera (learning renders
// thousands of them) and smoothed by a Gaussian before sampling: smoothing
// widens the basin in which intensities vary smoothly with the pose.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"

namespace invjac {

// The scenario camera seen at 1/downscale resolution (same field of view).
PinholeCamera downscaledCamera(const PinholeCamera& camera, int downscale);

struct IntensityLayout {
  int grid = 24;                 // grid x grid samples
  // Share of the target's half-size the grid spans; the grid covers only the
  // part of that region the desired camera sees, so a target that fills the
  // view keeps grid x grid samples.
  double region_scale = 0.9;
  bool disc = false;             // keep only samples inside the inscribed disc (roll-invariant support)
  // Keep only samples that stay in the image when the grid is rolled about
  // the optical axis (inside the disc about the principal point that the
  // image contains): the roll search then reads every sample of every
  // rolled grid from the view, even when the target fills the image.
  bool roll_disc = false;
  double blur_sigma_px = 2.0;    // Gaussian sigma in working-view pixels (0: none)
  bool normalize = false;        // zero mean, unit deviation (times 64) against gain and bias
  std::string describe() const;  // canonical text, for cache keys
};

class IntensityFeatures {
 public:
  // Samples laid out over the target's projection at desired_cMo seen by
  // `camera` (the working camera). Throws std::invalid_argument for a
  // layout with fewer than 2x2 samples, a negative blur, or a target not in view.
  IntensityFeatures(const PinholeCamera& camera, const PlanarTarget& target, const Pose& desired_cMo,
                    const IntensityLayout& layout);

  const PinholeCamera& camera() const { return camera_; }
  const IntensityLayout& layout() const { return layout_; }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  int size() const { return static_cast<int>(points_.size()); }
  // Every sample stays inside the image when the grid is rolled by any angle.
  bool rollSafe() const { return roll_safe_; }
  // The grid covers the whole target region (no sample was dropped by the
  // image edges or the roll disc): the target's outline is in the features.
  bool coversTarget() const { return covers_target_; }

  // The smoothed view (CV_32F) the samples are read from.
  cv::Mat smooth(const cv::Mat& view) const;
  // Features of a smoothed view, sampling the grid rotated by `roll` rad
  // about the optical axis (in normalized coordinates): the features the
  // camera rolled by `roll` about its optical axis would measure.
  Eigen::VectorXd sample(const cv::Mat& smoothed, double roll = 0.0) const;
  Eigen::VectorXd extract(const cv::Mat& view) const { return sample(smooth(view)); }
  // How well the grid rolled by `roll` matches x_star: the smallest mean
  // squared difference over the grid shifted by 0, ±shift_px/2 or ±shift_px in x and y,
  // over the samples that stay in the image (infinity when fewer than half
  // do). The shifts let a roll be recognised under a translation of the
  // order of the blur.
  double rollMatch(const cv::Mat& smoothed, const Eigen::VectorXd& x_star, double roll, double shift_px) const;
  // Features of the camera turned by `turn` about its centre (cMv = turn: a
  // roll, pan or tilt, an exact warp of the view whatever the scene): the
  // grid read where the rays turn * (q, 1) meet the image. Samples whose
  // ray leaves the image (or turns backwards) are not read: inside[k] is
  // false and the value is the caller's to choose.
  Eigen::VectorXd sampleTurned(const cv::Mat& smoothed, const Eigen::Matrix3d& turn, std::vector<bool>* inside) const;
  // How well the turned grid matches x_star: the mean squared difference
  // over the samples it reads in the image (infinity when under half do),
  // on every `stride`-th sample.
  double turnMatch(const cv::Mat& smoothed, const Eigen::VectorXd& x_star, const Eigen::Matrix3d& turn,
                   int stride = 1) const;
  // Features from gray levels read at points() by other means (e.g. the
  // point sampler used for learning): applies the layout's normalisation.
  Eigen::VectorXd fromSamples(const Eigen::VectorXf& values) const;

 private:
  PinholeCamera camera_;
  IntensityLayout layout_;
  std::vector<Eigen::Vector2d> points_;
  std::vector<Eigen::Vector2d> normalized_;
  bool roll_safe_ = false;
  bool covers_target_ = true;
};

}  // namespace invjac
