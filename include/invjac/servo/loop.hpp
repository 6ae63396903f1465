#pragma once
// The servo loop: a simulated free-flying eye-in-hand camera. Each
// iteration renders the view at the current pose (when the law needs one),
// extracts the law's features, computes its twist and moves the camera by
// the exponential map, cMo <- exp(xi)^-1 cMo.
#include <array>
#include <string>
#include <vector>

#include "invjac/geometry/corners.hpp"
#include "invjac/servo/law.hpp"

namespace invjac {

struct ServoOptions {
  int max_iterations = 1000;
  double converged_translation_m = 0.01;  // converged: both errors below these
  double converged_rotation_deg = 1.0;
  bool stop_when_converged = true;
  // The run is abandoned (not converged) when a corner comes this close to
  // the camera plane or the camera drifts this far from the goal.
  double min_depth_m = 0.05;
  double max_translation_error_m = 100.0;
  // Stalled (given up, not converged): the twist stayed below stall_twist
  // (norm of (v, w)) for stall_iterations iterations, e.g. with the target out of view.
  int stall_iterations = 50;
  double stall_twist = 1e-7;
  bool keep_views = false;  // keep each iteration's full-resolution view (for --video)
};

struct ServoStep {
  int iteration = 0;
  double translation_error_m = 0;  // of the pose at which the view was taken
  double rotation_error_rad = 0;
  double feature_error = 0;        // |x - x*| as the law defines it
  Corners corners_px;
  Vector6d twist = Vector6d::Zero();
  double render_ms = 0, feature_ms = 0, control_ms = 0;
};

// Why a servo run stopped.
enum class StopReason {
  Converged,      // within the convergence tolerances
  MaxIterations,  // the iteration budget ran out short of the goal
  BehindCamera,   // a corner of the target came closer than min_depth_m
  Diverged,       // non-finite twist, or the error beyond max_translation_error_m
  Stalled,        // the twist stayed below stall_twist for stall_iterations
  Interrupted,    // SIGINT/SIGTERM (core/interrupt.hpp)
};
// The names JSON and CSV outputs use: "converged", "max_iterations",
// "behind_camera", "diverged", "stalled", "interrupted".
std::string toString(StopReason reason);

struct ServoResult {
  std::string method;
  std::vector<ServoStep> steps;
  StopReason stop_reason = StopReason::MaxIterations;
  bool converged() const { return stop_reason == StopReason::Converged; }
  int iterations = 0;                 // control iterations made
  double final_translation_error_m = 0;
  double final_rotation_error_deg = 0;
  bool points_left_image = false;     // some corner left the image at some iteration
  double learn_ms = 0;
  double render_ms = 0, feature_ms = 0, control_ms = 0;  // means per iteration
  double ms_per_iteration = 0;
  std::vector<cv::Mat> views;         // 8-bit views when keep_views, one per step (the final pose's included)
};

// Runs `law` from initial_cMo towards desired_cMo.
ServoResult runServo(ServoLaw& law, const PinholeCamera& camera, const PlanarTarget& target, const Pose& desired_cMo,
                     const Pose& initial_cMo, const ServoOptions& options = {});

}  // namespace invjac
