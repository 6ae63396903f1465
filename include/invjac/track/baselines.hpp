#pragma once
// Baseline trackers for comparison, both initialised at the previous frame's
// estimate and both on the same 8-DOF homography:
//  - LucasKanadeTracker: forward-additive photometric least squares solved by
//    Ceres (photometric.hpp) on a coarse-to-fine pyramid, with gain and bias.
//  - EccTracker: OpenCV's cv::findTransformECC (MOTION_HOMOGRAPHY) on a
//    3-level pyramid.
// Both use the same loss test as the hyperplane tracker (NCC of a sample grid
// with the template).
#include <memory>

#include "invjac/track/frame_tracker.hpp"
#include "invjac/track/photometric.hpp"

namespace invjac {

struct BaselineOptions {
  int pyramid_levels = 3;
  int max_iterations = 30;      // per level
  double epsilon = 1e-4;        // ECC termination (correlation increment)
  int max_template_side = 400;  // template size in reference pixels (as the hyperplane tracker)
  LossOptions loss;

  void validate() const;  // throws std::invalid_argument naming the bad field
};

// The shared part: the rectified template, the sample grid and the loss test.
class TemplateBaseline : public FrameTracker {
 public:
  explicit TemplateBaseline(const BaselineOptions& options) : options_(options) { options_.validate(); }
  void initialize(const cv::Mat& frame, const Corners& corners) override;
  TrackStep track(const cv::Mat& frame) override;
  double initializeMs() const override { return init_ms_; }

  // One alignment from homography H (reference -> image); throws
  // std::runtime_error when the method fails to converge.
  virtual Eigen::Matrix3d align(const cv::Mat& frame, const Eigen::Matrix3d& H, int* iterations) const = 0;
  Corners corners(const Eigen::Matrix3d& H) const;
  Eigen::Matrix3d homographyFor(const Corners& corners) const;

 protected:
  virtual void prepare() = 0;  // after the template is extracted
  BaselineOptions options_;
  cv::Mat template_;  // CV_32F, reference coordinates
  // The part of template_ that was inside the first frame: the whole of it,
  // or for a template across the border the largest rectangle found by
  // trimming the rows and columns that reach outside.
  cv::Rect inside_;
  int width_ = 0, height_ = 0;
  Eigen::Matrix3d H_ = Eigen::Matrix3d::Identity();
  std::vector<Eigen::Vector2d> grid_;
  Eigen::VectorXf grid_values_;
  double init_ms_ = 0;
};

class LucasKanadeTracker : public TemplateBaseline {
 public:
  explicit LucasKanadeTracker(const BaselineOptions& options = {}) : TemplateBaseline(options) {}
  std::string method() const override { return "lk-ceres"; }
  Eigen::Matrix3d align(const cv::Mat& frame, const Eigen::Matrix3d& H, int* iterations) const override;

 protected:
  void prepare() override;

 private:
  std::unique_ptr<PhotometricAligner> aligner_;
};

class EccTracker : public TemplateBaseline {
 public:
  explicit EccTracker(const BaselineOptions& options = {}) : TemplateBaseline(options) {}
  std::string method() const override { return "ecc"; }
  Eigen::Matrix3d align(const cv::Mat& frame, const Eigen::Matrix3d& H, int* iterations) const override;

 protected:
  void prepare() override;

 private:
  std::vector<cv::Mat> template_pyramid_;
};

}  // namespace invjac
