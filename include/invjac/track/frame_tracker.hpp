#pragma once
// The interface the tracking loop (and invjac-track) drives: the hyperplane
// tracker and the baselines (Lucas-Kanade on Ceres, OpenCV ECC) all track a
// quadrilateral from frame to frame.
#include <opencv2/core.hpp>
#include <string>

#include "invjac/track/homography.hpp"

namespace invjac {

// Why a frame is reported lost.
enum class LossReason {
  None,             // tracked
  AlignmentFailed,  // the method's optimiser gave up (baselines)
  NonFiniteWarp,
  DegenerateWarp,   // the quadrilateral folds, is mirrored or too small
  OutOfView,        // too few of the template's samples inside the frame
  FewInliers,       // too few samples agree with the template
  LowCorrelation,   // the agreeing samples correlate too weakly with it
  ImplausibleMotion,  // the quadrilateral changed shape or size more than a frame allows (hyperplane tracker)
  VerificationMismatch,  // the verification samples (no predictor used them) do not match (hyperplane tracker)
  AmbiguousMatch,   // recovery found several places that pass the checks, far apart (hyperplane tracker)
  Unconfirmed,      // recovery found the target; the next frame must confirm it (hyperplane tracker)
};
std::string toString(LossReason reason);  // "tracked", "alignment failed", "non-finite warp", ...

struct TrackStep {
  Corners corners;            // the estimate (when lost: the last good one, or an unconfirmed recovery)
  double correlation = 0;  // NCC of the samples with the template
  int iterations = 0;      // predictor / optimiser iterations spent
  LossReason loss = LossReason::None;
  std::string reason;      // toString(loss) with the details, for people ("" when ok)
  // false: the target is considered lost in this frame.
  bool ok() const { return loss == LossReason::None; }
};

class FrameTracker {
 public:
  virtual ~FrameTracker() = default;
  virtual std::string method() const = 0;
  // Prepares on the first frame (learning, template extraction). Throws
  // std::invalid_argument for unusable corners.
  virtual void initialize(const cv::Mat& frame, const Corners& corners) = 0;
  // Tracks the next frame (CV_8UC1), starting from the previous estimate.
  virtual TrackStep track(const cv::Mat& frame) = 0;
  // Milliseconds spent in initialize() (learning for the hyperplane tracker).
  virtual double initializeMs() const = 0;
};

// Loss test shared by all methods.
struct LossOptions {
  // NCC of the agreeing samples vs the template (robustCorrelation) below
  // this, or fewer than min_inliers of the samples agreeing: lost.
  double min_correlation = 0.75;
  double min_inliers = 0.6;
  double min_inside = 0.7;       // share of the template's samples inside the frame
  double min_area_px = 25;       // smaller (or folded) quadrilaterals: lost

  void validate() const;  // throws std::invalid_argument naming the bad field
};

// How well an estimate matches the template on a frame: robust NCC of the
// agreeing samples, the share of the samples inside the frame, and the share
// of those that agree.
struct TemplateMatch {
  double ncc = 0, inside = 0, inliers = 0;
  // The share of the salient samples (normalised reference beyond one
  // standard deviation: the texture, on a mostly flat template) that agree.
  // A robust correlation drops the disagreeing samples, and on a template
  // whose texture is a few blobs those are the only ones that tell a wrong
  // warp (hyperplane tracker's verification samples; 1 when not measured).
  double salient_inliers = 1;
};

// The loss test shared by all methods: why an estimate with these image
// corners and this match is not a track (None when it is). `message` gets
// the reason with its details.
LossReason lossTest(const LossOptions& options, const Corners& corners, const TemplateMatch& match,
                    std::string* message = nullptr);

}  // namespace invjac
