#pragma once
// A control law of the servo loop: turns what the camera sees into a twist.
//
// The loop calls features() (feature extraction, timed apart) then control()
// (the law itself: for J⊕ methods one matrix-vector product). Laws may keep
// state between iterations (e.g. the active stage of a cascade); reset()
// clears it and clone() gives an independent copy sharing the learned,
// immutable matrices, so studies can run trials in parallel.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "invjac/core/angles.hpp"
#include "invjac/geometry/corners.hpp"
#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/learning_options.hpp"

namespace invjac {

// The servo set-up every law is prepared for.
struct ServoContext {
  PinholeCamera camera;
  std::shared_ptr<const PlanarTarget> target;
  Pose desired_cMo;
  double lambda = 0.2;
  // Learning of J⊕ laws (the scenario's "learning" block): unset fields
  // take the defaults derived from the scene.
  PointsLearningOptions points;
  IntensityLearningOptions intensity;
  std::uint64_t seed = 1;
  std::string cache_dir;  // empty: no on-disk cache
  int threads = 0;        // 0: all cores
  bool progress = false;
};

// What the camera sees at one iteration.
struct Observation {
  cv::Mat view;                                // CV_32F view at viewCamera(), when the law needs one
  Corners corners_px;   // target corners (TL, TR, BR, BL), pixels
  std::array<double, 4> depths{};              // their depths in the current camera frame
};

class ServoLaw {
 public:
  virtual ~ServoLaw() = default;
  virtual std::string name() const = 0;
  // The camera the law wants views from (e.g. a reduced-resolution copy of
  // the scenario's camera); nullptr when it works on image points only.
  virtual const PinholeCamera* viewCamera() const { return nullptr; }
  virtual Eigen::VectorXd features(const Observation& obs) = 0;
  // Twist (v, w) in the current camera frame, from features x.
  virtual Vector6d control(const Eigen::VectorXd& x, const Observation& obs) = 0;
  // |x - x*| of the features last passed to control().
  virtual double featureError() const = 0;
  virtual void reset() {}
  // The goal as the loop's own camera sees it (a view at viewCamera() from
  // the desired pose): laws on images take their desired features from it,
  // as a real camera takes the reference image at the goal.
  virtual void setGoalView(const cv::Mat& /*view*/) {}
  virtual std::unique_ptr<ServoLaw> clone() const = 0;
  // Wall time spent learning (0 when loaded from the cache or not learned).
  virtual double learnMilliseconds() const { return 0; }
};

// How the servo loop renders what the camera sees, and the intensity laws
// the views they learn from: a filter continuous in the pose
// (RenderOptions::continuous_filter), without which no law on lightly
// smoothed intensities can hold a fronto-parallel goal.
RenderOptions servoRenderOptions();

// The normalized image coordinates (x0, y0, ..., x3, y3) of the target's
// corners at cMo, and their depths.
Eigen::VectorXd cornerFeatures(const PlanarTarget& target, const Pose& cMo);
std::array<double, 4> cornerDepths(const PlanarTarget& target, const Pose& cMo);

}  // namespace invjac
