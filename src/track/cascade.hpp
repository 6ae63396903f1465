#pragma once
// Private: one pass of the hyperplane tracker's cascade over a frame, and the
// template match of a state. HyperplaneTracker drives it; tests and the
// benchmarks reach it through the source include path.
//
// From estimate s, for every level from `first_level`, up to `iterations`
// times: sample the frame at s.H * points, dx = x - x_ref over the present
// samples, dtheta = J⊕ dx, s = correct(s, dtheta); leave the level early when
// the implied corner motion is small. Each level starts from the best state
// visited so far.
#include <opencv2/core.hpp>
#include <vector>

#include "invjac/track/cascade_options.hpp"
#include "invjac/track/frame_tracker.hpp"
#include "invjac/track/model.hpp"

namespace invjac {

// The sample residual of a state, with the samples the prediction leaves
// out (outside the frame; in a robust pass also outliers such as an
// occluder). Buffers are reused from one iteration to the next.
struct SampleResidual {
  Eigen::VectorXf raw, dx;       // gray levels; dx = x - x_ref, 0 where missing
  std::vector<char> inside, present;
  std::vector<int> missing;      // ascending
  std::vector<float> scratch, median_scratch;
  double cost = 0;               // what a pass minimises over the states it visits
};

// Robust NCC with the reference gray levels over the samples of `points`
// (reference coordinates) seen through H that fall inside the frame, the
// share inside and the share of those that agree.
// salient: also measure TemplateMatch::salient_inliers (else left at 1).
TemplateMatch matchSamples(const cv::Mat& frame, const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points,
                           const Eigen::VectorXf& reference_raw, bool salient = false);

// Sums of the model's reference gray levels and of their squares.
struct ReferenceSums {
  double sum = 0, squares = 0;
};

class Cascade {
 public:
  // Keeps references: model and warp must outlive the cascade. aligned: a
  // final alignment follows, so the last level may exit early too.
  Cascade(const TrackerModel& model, const WarpModel& warp, const CascadeOptions& options, bool aligned);

  struct Pass {
    WarpState state;     // the state that matched the template best
    int iterations = 0;  // predictions made
  };
  // robust: leave outlying samples out (occluders).
  Pass run(const cv::Mat& frame, const WarpState& start, bool robust = false, std::size_t first_level = 0) const;

  // Robust NCC with the template over the samples of state s inside the
  // frame, the share inside and the share of those that agree.
  TemplateMatch match(const cv::Mat& frame, const WarpState& s) const;

  // The first level whose range is at most `range` (the last one if none).
  std::size_t firstLevelWithin(double range) const;

 private:
  // Samples the frame at s into r: dx over the present samples, normalised on
  // them alone to the reference's statistics there (so a gain/bias change
  // still cancels when part of the target is hidden).
  void residual(const cv::Mat& frame, const WarpState& s, bool robust, SampleResidual& r) const;

  const TrackerModel& model_;
  const WarpModel& warp_;
  CascadeOptions options_;
  bool aligned_;
  WarpState reference_;
  ReferenceSums reference_sums_;
};

}  // namespace invjac
