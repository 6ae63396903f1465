#pragma once
// Random camera displacements around the desired pose: the perturbations
// J⊕ is learned from, and the initial poses of convergence studies.
//
// A displacement is the pose cdMc of the current camera in the desired camera
// frame. Its parameters are the twist log(cdMc) (v, w): the camera at
// displacement theta sees the target at cMo = applyTwist(cdMo, theta), and
// moving by twist -lambda theta brings it (1 - lambda) of the way home.
#include <cstdint>
#include <string>

#include "invjac/core/random.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/learn/sampler.hpp"

namespace invjac {

struct DisplacementDistribution {
  enum class Shape {
    Ball,  // |theta u| <= max_rotation, |t| <= max_translation, uniform in volume
    Box,   // each component uniform in [-max, max]
  };
  enum class Centre {
    Camera,  // the camera rotates about its own centre
    Target,  // the camera orbits the point at target_depth_m on its optical axis
  };
  Shape shape = Shape::Ball;
  Centre centre = Centre::Target;
  double max_rotation_rad = 0;
  double max_translation_m = 0;
  // Extra rotation about the optical axis, uniform in [-max_roll, max_roll],
  // composed after the ball/box rotation (0: none). Lets the learning set
  // cover the paper's large rolls without huge tilts.
  double max_roll_rad = 0;
  // Share of the draws that get the extra roll (the others get none).
  double roll_fraction = 1.0;
  double target_depth_m = 1;  // orbit centre for Centre::Target

  // Throws std::invalid_argument naming the bad field.
  void validate() const;
  // Canonical text of every field, for cache keys.
  std::string describe() const;
};

// One draw, as the pose cdMc.
Pose drawDisplacement(const DisplacementDistribution& dist, Rng& rng);

// The orbit of Centre::Target: rotation R about the point (0, 0, depth) of the
// desired camera frame, then translation t.
Pose orbitDisplacement(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double depth);

// A learner sampler drawing log(cdMc) twists from dist.
FunctionSampler displacementSampler(const DisplacementDistribution& dist);

}  // namespace invjac
