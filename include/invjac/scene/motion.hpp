#pragma once
// Smooth random camera trajectories around a planar target, for synthetic
// sequences. Each model fixes the per-frame corner motion (RMS over the 4
// corners of their image displacement between consecutive frames) within a
// range, by re-timing a smooth random 6-DOF path so that the image moves at
// the wanted speed; the path itself keeps the whole target in view (except
// leave-view, which slides it out of the image and back).
#include <cstdint>
#include <string>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/scene/view.hpp"

namespace invjac {

enum class MotionModel { Slow, Medium, Fast, VeryFast, LeaveView };

// "slow", "medium", "fast", "very-fast", "leave-view"; throws
// std::invalid_argument listing the valid names.
MotionModel parseMotionModel(const std::string& name);
std::string motionModelName(MotionModel model);

struct MotionSpec {
  double min_px_per_frame, max_px_per_frame;  // corner motion range
  double centre_range_px_x, centre_range_px_y;  // target centre's excursion from the image centre
  double target_px;                             // nominal target size in the image (width)
  double depth_ratio;                           // depth varies by +-depth_ratio around nominal
  double tilt_deg;                              // out-of-plane rotations about x and y
  double roll_deg;                              // rotation about the optical axis
  bool leaves_view;                             // slides out of the image and back
};
MotionSpec motionSpec(MotionModel model);

// RMS over the 4 corners of the distance between a and b, in pixels.
double cornerDistance(const Corners& a, const Corners& b);

// One pose cMo per frame; deterministic in seed. Throws std::invalid_argument
// for frames < 2, std::runtime_error if no trajectory keeping the target in
// view is found (image too small for the target).
std::vector<Pose> generateTrajectory(const PinholeCamera& camera, const PlanarTarget& target, MotionModel model,
                                     int frames, std::uint64_t seed);

}  // namespace invjac
