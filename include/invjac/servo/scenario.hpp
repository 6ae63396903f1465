#pragma once
// A servo scenario: camera, target, desired pose, the camera's initial
// displacement from it, the gain and the learning set-up.
#include <memory>
#include <string>
#include <vector>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/servo/law.hpp"
#include "invjac/servo/loop.hpp"

namespace invjac {

// The largest camera a scenario may have (16 Mpx, the tracker's template
// limit too): each servo iteration renders and blurs the whole view.
constexpr double kMaxServoViewPixels = 16e6;

struct Scenario {
  std::string name;
  // Defaults are the paper's set-up: 640x480, focal 500 px, principal point
  // at the image centre, a 1 m builtin target seen centred from 3 m.
  PinholeCamera camera{500, 500, 319.5, 239.5, 640, 480};
  std::string texture = "builtin";  // as given ("builtin" or a path)
  std::shared_ptr<const PlanarTarget> target;
  Pose desired_cMo{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 3)};
  // Pose of the initial camera in the desired camera frame (cdMc).
  Pose initial_displacement;
  double lambda = 0.2;
  int max_iterations = 1000;
  // Converged: translation and rotation errors below these.
  double converged_translation_m = 0.001;
  double converged_rotation_deg = 0.1;
  // How the learned laws are trained; unset fields follow the scene
  // (defaultPointsLearning, intensityOptionsFor).
  PointsLearningOptions points;
  IntensityLearningOptions intensity;
  std::uint64_t seed = 1;

  Pose initialCMo() const { return initial_displacement.inverse() * desired_cMo; }
  // Throws std::invalid_argument naming the impossible value (non-positive
  // gain or sizes, a target corner behind or on the camera plane at the
  // desired or initial pose, a learning setting out of range, ...).
  void validate() const;
  ServoContext context(const std::string& cache_dir = "", int threads = 0, bool progress = false) const;
  // The loop's options for this scenario: its iteration limit and convergence tolerances.
  ServoOptions servoOptions() const;
};

// paper-rot50, paper-rot160, paper-rot180 (rotations about the optical axis)
// and paper-complex (50° about x then 50° about z, on the orbit that keeps
// the target centred: see docs/servo.md).
const std::vector<std::string>& paperScenarioNames();
// Throws std::invalid_argument for an unknown name, listing the known ones.
Scenario paperScenario(const std::string& name);

}  // namespace invjac
