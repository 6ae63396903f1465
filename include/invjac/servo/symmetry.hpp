#pragma once
// Rolls under which the goal view looks the same (a texture with rotational
// symmetry, e.g. a grid of dots): the intensity laws cannot tell such rolls
// from the goal, so a start rolled by one of them converges to the wrong
// pose. Detected once, when a law is prepared, and reported (docs/servo.md).
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"

namespace invjac {

struct RollSymmetry {
  std::vector<double> rolls_deg;       // rolls in (0, 360) at which the view repeats
  std::vector<double> residual_ratio;  // their RMS residual over the median residual of all rolls
  bool symmetric() const { return !rolls_deg.empty(); }
};

// Reads the smoothed goal view (working camera, Gaussian sigma 4 px) on a
// disc of samples over the target, rolled about the optical axis by 5° steps,
// and keeps the local minima of the residual whose ratio to the median
// residual is below `threshold` and that lie at least 20° from the goal.
RollSymmetry detectRollSymmetry(const PinholeCamera& working_camera, const PlanarTarget& target,
                                const Pose& desired_cMo, double threshold = 0.2);

}  // namespace invjac
