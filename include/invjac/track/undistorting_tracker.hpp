#pragma once
// Tracking through a lens: the wrapped tracker sees each frame as the pinhole
// camera would take it (FrameUndistorter), so a homography and the pose
// warp hold exactly; the corners it is given and those it reports are in
// the frames as read (observed pixels), mapped through the lens model. What
// TrackSetup builds when the camera has distortion.
#include <memory>

#include "invjac/geometry/lens.hpp"
#include "invjac/track/frame_tracker.hpp"
#include "invjac/track/tracker.hpp"

namespace invjac {

class UndistortingTracker : public FrameTracker {
 public:
  UndistortingTracker(std::unique_ptr<FrameTracker> inner, const CalibratedCamera& camera);

  std::string method() const override { return inner_->method(); }
  // Throws std::invalid_argument for a corner outside what the lens model
  // can undistort, or a frame of another size than the camera's.
  void initialize(const cv::Mat& frame, const Corners& corners) override;
  TrackStep track(const cv::Mat& frame) override;
  double initializeMs() const override { return inner_->initializeMs(); }

  const FrameTracker& inner() const { return *inner_; }

 private:
  std::unique_ptr<FrameTracker> inner_;
  CalibratedCamera camera_;
  FrameUndistorter undistort_;
};

// The hyperplane tracker `tracker` is or wraps (nullptr: a baseline).
const HyperplaneTracker* hyperplaneOf(const FrameTracker& tracker);

}  // namespace invjac
