#include "invjac/servo/loop.hpp"

#include <cmath>
#include <memory>
#include <optional>

#include "invjac/core/angles.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/scene/view.hpp"

namespace invjac {

std::string toString(StopReason reason) {
  switch (reason) {
    case StopReason::Converged: return "converged";
    case StopReason::MaxIterations: return "max_iterations";
    case StopReason::BehindCamera: return "behind_camera";
    case StopReason::Diverged: return "diverged";
    case StopReason::Stalled: return "stalled";
    case StopReason::Interrupted: return "interrupted";
  }
  return "unknown";
}
ServoResult runServo(ServoLaw& law, const PinholeCamera& camera, const PlanarTarget& target, const Pose& desired_cMo,
                     const Pose& initial_cMo, const ServoOptions& options) {
  ServoResult r;
  r.method = law.name();
  r.learn_ms = law.learnMilliseconds();
  law.reset();
  std::unique_ptr<ViewRenderer> renderer;
  if (const PinholeCamera* vc = law.viewCamera()) renderer = std::make_unique<ViewRenderer>(*vc, target, servoRenderOptions());
  std::unique_ptr<ViewRenderer> full_renderer;
  if (options.keep_views) full_renderer = std::make_unique<ViewRenderer>(camera, target, servoRenderOptions());
  const double rot_tol = options.converged_rotation_deg * kDegree;
  Pose cMo = initial_cMo;
  int still = 0;
  for (int it = 0;; ++it) {
    ServoStep step;
    step.iteration = it;
    const PoseError err = poseError(desired_cMo, cMo);
    step.translation_error_m = err.translation_m;
    step.rotation_error_rad = err.rotation_rad;
    const auto corners = target.corners();
    Observation obs;
    bool behind = false;
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector3d Xc = cMo * corners[k];
      obs.depths[k] = Xc.z();
      behind = behind || Xc.z() < options.min_depth_m;
      obs.corners_px[k] = camera.project(Xc);
      if (!camera.contains(obs.corners_px[k])) r.points_left_image = true;
    }
    step.corners_px = obs.corners_px;
    r.final_translation_error_m = err.translation_m;
    r.final_rotation_error_deg = err.rotation_rad / kDegree;
    const bool done = err.translation_m < options.converged_translation_m && err.rotation_rad < rot_tol;
    std::optional<StopReason> stop;
    if (behind) stop = StopReason::BehindCamera;
    else if (!std::isfinite(err.translation_m) || err.translation_m > options.max_translation_error_m)
      stop = StopReason::Diverged;
    else if (done && options.stop_when_converged) stop = StopReason::Converged;
    else if (still >= options.stall_iterations) stop = StopReason::Stalled;
    else if (it >= options.max_iterations) stop = done ? StopReason::Converged : StopReason::MaxIterations;
    else if (interrupted()) stop = StopReason::Interrupted;
    if (stop) {
      r.stop_reason = *stop;
      if (full_renderer) r.views.push_back(full_renderer->render(cMo));  // the last pose too: one view per step
      r.steps.push_back(step);
      break;
    }
    Stopwatch watch;
    if (renderer) obs.view = renderer->renderFloat(cMo);
    step.render_ms = watch.ms();
    watch.restart();
    const Eigen::VectorXd x = law.features(obs);
    step.feature_ms = watch.ms();
    watch.restart();
    const Vector6d xi = law.control(x, obs);
    step.control_ms = watch.ms();
    step.feature_error = law.featureError();
    step.twist = xi;
    if (full_renderer) r.views.push_back(full_renderer->render(cMo));
    r.steps.push_back(step);
    if (!xi.allFinite()) {
      r.stop_reason = StopReason::Diverged;
      break;
    }
    still = xi.norm() < options.stall_twist ? still + 1 : 0;
    cMo = applyTwist(cMo, xi);
    r.iterations = it + 1;
  }
  double rs = 0, fs = 0, cs = 0;
  int n = 0;
  for (const auto& s : r.steps)
    if (s.iteration < r.iterations) rs += s.render_ms, fs += s.feature_ms, cs += s.control_ms, ++n;
  if (n > 0) {
    r.render_ms = rs / n;
    r.feature_ms = fs / n;
    r.control_ms = cs / n;
    r.ms_per_iteration = r.render_ms + r.feature_ms + r.control_ms;
  }
  return r;
}

}  // namespace invjac
