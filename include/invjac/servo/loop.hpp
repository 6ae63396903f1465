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

// Where the loop's views come from: ViewRenderer, the renderer the
// intensity laws learn from, or the independent ray caster
// (scene/raycast.hpp: supersampled rays, bicubic texture reads, no
// mip-maps), to run the laws on views they were not learned from.
enum class ServoViews { Render, Raycast };
// "render", "raycast"; parseServoViews throws std::invalid_argument otherwise.
std::string toString(ServoViews views);
ServoViews parseServoViews(const std::string& name);

struct ServoOptions {
  int max_iterations = 1000;
  // Converged: both pose errors below these (true errors, from the
  // simulation's poses): 1 mm and 0.1°.
  double converged_translation_m = 0.001;
  double converged_rotation_deg = 0.1;
  bool stop_when_converged = true;
  // Behind the camera: a corner came this close to the camera plane.
  double min_depth_m = 0.05;
  // Diverged: the translation error beyond max_translation_error_m, or more
  // than divergence_depths desired depths Z* beyond the initial error (the
  // camera moves away from the goal).
  double max_translation_error_m = 100.0;
  double divergence_depths = 2.0;
  // Target lost: for lost_iterations iterations in a row the target covered
  // under lost_coverage of the image share it covers at the goal (it left
  // the view), or over the last lost_iterations iterations the features
  // changed by less than freeze_change times the feature error while that
  // error did not fall and the camera moved at least freeze_motion (in
  // desired depths Z* plus radians): the camera moves, what it sees does not.
  double lost_coverage = 0.25;
  int lost_iterations = 20;
  double freeze_change = 1e-3;
  double freeze_motion = 0.01;
  // Stalled (given up, not converged): the twist stayed below stall_twist
  // (norm of (v, w)) for stall_iterations iterations.
  int stall_iterations = 50;
  double stall_twist = 1e-7;
  ServoViews views = ServoViews::Render;
  int raycast_supersampling = 4;  // rays per pixel side with ServoViews::Raycast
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
  Diverged,       // non-finite twist, or the camera beyond the divergence bound
  TargetLost,     // the target left the view, or the features froze while the error stayed
  Stalled,        // the twist stayed below stall_twist for stall_iterations
  Interrupted,    // SIGINT/SIGTERM (core/interrupt.hpp)
};
// The names JSON and CSV outputs use: "converged", "max_iterations",
// "behind_camera", "diverged", "target_lost", "stalled", "interrupted".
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
