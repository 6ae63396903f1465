#include "invjac/track/undistorting_tracker.hpp"

#include <stdexcept>
#include <utility>

namespace invjac {

UndistortingTracker::UndistortingTracker(std::unique_ptr<FrameTracker> inner, const CalibratedCamera& camera)
    : inner_(std::move(inner)), camera_(camera), undistort_(camera) {}

void UndistortingTracker::initialize(const cv::Mat& frame, const Corners& corners) {
  const Corners ideal = camera_.undistort(corners);
  for (const auto& c : ideal)
    if (!c.allFinite())
      throw std::invalid_argument("a corner lies where the lens model cannot be undistorted (" +
                                  camera_.lens.describe() + ")");
  inner_->initialize(undistort_(frame), ideal);
}

TrackStep UndistortingTracker::track(const cv::Mat& frame) {
  TrackStep step = inner_->track(undistort_(frame));
  step.corners = camera_.distort(step.corners);
  return step;
}

const HyperplaneTracker* hyperplaneOf(const FrameTracker& tracker) {
  if (const auto* u = dynamic_cast<const UndistortingTracker*>(&tracker)) return hyperplaneOf(u->inner());
  return dynamic_cast<const HyperplaneTracker*>(&tracker);
}

}  // namespace invjac
