#pragma once
// The hyperplane template tracker (Jurie & Dhome, PAMI 2002): a cascade of
// learned linear predictors J⊕, coarse to fine, each applied a few times.
//
// One cascade pass from estimate s: for every level, up to `iterations`
// times: sample the frame at s.H * points, normalise, dx = x - x_ref,
// dtheta = J⊕ dx, s = correct(s, dtheta) (warp.hpp); leave the level early when
// the implied corner motion is small (level_exit of its range; min_update_px
// on the last level). Each level starts from the best state visited so far.
//
// Frame to frame the pass starts from the previous estimate (or a
// constant-velocity prediction). A frame whose result fails the loss test
// (NCC with the template, share inside the image, a valid quadrilateral) is
// retried from the last good estimate and from a few coarse shifts around it;
// if all fail the frame is reported lost and the last good estimate kept.
#include <memory>
#include <optional>

#include "invjac/track/frame_tracker.hpp"
#include "invjac/track/learning.hpp"
#include "invjac/track/model.hpp"
#include "invjac/track/photometric.hpp"

namespace invjac {

struct TrackOptions {
  int iterations = 4;             // per cascade level (at most)
  double min_update_px = 0.02;    // early exit of the last level
  // Early exit of the other levels: an update below this fraction of the
  // level's range (in corner px) leaves the estimate well inside the next
  // level's range.
  double level_exit = 0.2;
  bool constant_velocity = false;
  // When a pass ends with NCC below this (or the robust pass won on the
  // previous frame), run a second pass that leaves out samples beyond 3
  // robust sigmas (occlusions) and keep the better one; recovery passes are
  // robust too. 0: never.
  double robust_below = 0.99;
  // The robust pass refines the first pass's result with the levels of
  // range up to this (an occluder drags the first pass by a few px at most
  // when it does not make it go astray)...
  double robust_refine_range = 0.03;
  // ...and below this NCC the first pass went astray: the robust pass also
  // runs the whole cascade from where the first one started.
  double astray_below = 0.9;
  bool refine = false;            // Ceres photometric refinement after the cascade (homography only)
  int recovery_shifts = 8;        // coarse re-tries around the last good estimate
  LossOptions loss;
  // The refinement is robust: it runs on frames with occluders too.
  PhotometricOptions refinement = [] {
    PhotometricOptions o;
    o.robust = true;
    return o;
  }();
};

// The sample residual of a state, with the samples the prediction leaves
// out (outside the frame; in a robust pass also outliers such as an
// occluder). Buffers are reused from one iteration to the next.
struct SampleResidual {
  Eigen::VectorXf raw, dx;       // gray levels; dx = x - x_ref, 0 where missing
  std::vector<char> inside, present;
  std::vector<int> missing;      // ascending
  std::vector<float> scratch;
  double cost = 0;               // what align() minimises over the states it visits
};

class HyperplaneTracker : public FrameTracker {
 public:
  // Learns its model in initialize().
  HyperplaneTracker(const LearnConfig& learn, const TrackOptions& options = {});
  // Uses a given (e.g. loaded) model; initialize() only places it.
  HyperplaneTracker(TrackerModel model, const TrackOptions& options = {});

  std::string method() const override { return "invjac"; }
  void initialize(const cv::Mat& frame, const Quad& corners) override;
  TrackStep track(const cv::Mat& frame) override;
  double initializeMs() const override { return init_ms_; }

  const TrackerModel& model() const;
  const WarpModel& warp() const { return *warp_; }
  const WarpState& state() const { return state_; }

  // One cascade pass from `start` on `frame` (levels first_level onwards);
  // returns the state that matched the template best and counts iterations
  // (used by tests and the convergence study). robust: leave outlying
  // samples out.
  WarpState align(const cv::Mat& frame, const WarpState& start, int* iterations = nullptr, bool robust = false,
                  std::size_t first_level = 0) const;
  // Robust NCC with the template (features.hpp) over the samples inside the
  // frame for state s, with the share of samples inside and the share of the
  // inside ones that agree.
  double correlation(const cv::Mat& frame, const WarpState& s, double* inside = nullptr, double* inliers = nullptr) const;

 private:
  // Samples the frame at s into r: dx over the present samples, normalised on
  // them alone to the reference's statistics there (so a gain/bias change
  // still cancels when part of the target is hidden).
  void residual(const cv::Mat& frame, const WarpState& s, bool robust, SampleResidual& r) const;
  // How well state s matches the template on a frame (correlation() with
  // its shares), and "" when that makes s a plausible track, else why not.
  struct Match {
    double ncc = 0, inside = 0, inliers = 0;
  };
  Match match(const cv::Mat& frame, const WarpState& s) const;
  std::string lossReason(const WarpState& s, const Match& mt) const;

  LearnConfig learn_;
  TrackOptions options_;
  std::optional<TrackerModel> model_;
  std::unique_ptr<WarpModel> warp_;
  WarpState reference_;
  WarpState state_, previous_, last_good_;
  bool have_previous_ = false;
  bool occluded_ = false;
  std::unique_ptr<PhotometricAligner> refiner_;
  double init_ms_ = 0;
};

}  // namespace invjac
