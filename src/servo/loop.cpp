#include "invjac/servo/loop.hpp"

#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "invjac/core/angles.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/scene/raycast.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/image_coverage.hpp"
#include "invjac/servo/interaction.hpp"

namespace invjac {

std::string toString(StopReason reason) {
  switch (reason) {
    case StopReason::Converged: return "converged";
    case StopReason::MaxIterations: return "max_iterations";
    case StopReason::BehindCamera: return "behind_camera";
    case StopReason::Diverged: return "diverged";
    case StopReason::TargetLost: return "target_lost";
    case StopReason::Stalled: return "stalled";
    case StopReason::Interrupted: return "interrupted";
  }
  return "unknown";
}

std::string toString(ServoViews views) { return views == ServoViews::Raycast ? "raycast" : "render"; }

ServoViews parseServoViews(const std::string& name) {
  if (name == "render") return ServoViews::Render;
  if (name == "raycast") return ServoViews::Raycast;
  throw std::invalid_argument("unknown view source '" + name + "' (known: render, raycast)");
}

namespace {

// The view of the target at cMo as the law's camera sees it, from the
// chosen renderer.
class ViewSource {
 public:
  ViewSource(const PinholeCamera& camera, const PlanarTarget& target, const ServoOptions& o)
      : camera_(camera), views_(o.views) {
    if (views_ == ServoViews::Render) {
      renderer_ = std::make_unique<ViewRenderer>(camera, target, servoRenderOptions());
      return;
    }
    RaycastPlane plane;
    target.texture().convertTo(plane.texture, CV_32F);
    plane.width_m = target.widthMetres(), plane.height_m = target.heightMetres();
    plane.shaded = false;  // the texture as is: the renderers differ, not the lighting
    planes_ = {plane};
    ray_options_.supersampling = o.raycast_supersampling;
    ray_options_.background = servoRenderOptions().background;
  }
  cv::Mat operator()(const Pose& cMo) const {
    if (renderer_) return renderer_->renderFloat(cMo);
    return raycastView(camera_, planes_, [&cMo](double) { return PlanePoses{cMo}; }, RaycastLight{}, ray_options_);
  }

 private:
  PinholeCamera camera_;
  ServoViews views_;
  std::unique_ptr<ViewRenderer> renderer_;
  std::vector<RaycastPlane> planes_;
  RaycastOptions ray_options_;
};

// What the loop remembers of the last lost_iterations iterations to tell a
// lost target: the features, the feature error and how far the camera moved.
struct FeatureHistory {
  struct Entry {
    Eigen::VectorXd x;
    double error, motion;
  };
  std::deque<Entry> window;
  // The features changed by less than `change` times the feature error over
  // the whole window, that error did not fall, and the camera moved at
  // least `motion` (in desired depths and radians; at a spurious
  // equilibrium the twist dies out and the run ends stalled instead).
  bool frozen(int length, double change, double motion) const {
    if (static_cast<int>(window.size()) <= length || window.back().x.size() == 0) return false;
    const Entry &a = window.front(), &b = window.back();
    if (a.x.size() != b.x.size() || !(b.error > 0)) return false;
    double moved = 0;
    for (std::size_t k = 1; k < window.size(); ++k) moved += window[k - 1].motion;
    const double rms_change = (b.x - a.x).norm() / std::sqrt(static_cast<double>(b.x.size()));
    return rms_change < change * b.error && b.error >= a.error && moved >= motion;
  }
  void push(Eigen::VectorXd x, double error, double motion, int length) {
    window.push_back({std::move(x), error, motion});
    while (static_cast<int>(window.size()) > length + 1) window.pop_front();
  }
};

}  // namespace

ServoResult runServo(ServoLaw& law, const PinholeCamera& camera, const PlanarTarget& target, const Pose& desired_cMo,
                     const Pose& initial_cMo, const ServoOptions& options) {
  ServoResult r;
  r.method = law.name();
  r.learn_ms = law.learnMilliseconds();
  law.reset();
  std::unique_ptr<ViewSource> renderer;
  if (const PinholeCamera* vc = law.viewCamera()) renderer = std::make_unique<ViewSource>(*vc, target, options);
  // Another renderer than the one the law learned from: its goal view is
  // that renderer's too.
  if (renderer && options.views != ServoViews::Render) law.setGoalView((*renderer)(desired_cMo));
  std::unique_ptr<ViewRenderer> full_renderer;
  if (options.keep_views) full_renderer = std::make_unique<ViewRenderer>(camera, target, servoRenderOptions());
  const double rot_tol = options.converged_rotation_deg * kDegree;
  const double depth = planeDepth(desired_cMo, 0, 0);
  const double goal_coverage = imageCoverage(camera, projectCorners(camera, target, desired_cMo));
  const double diverged_at = std::min(options.max_translation_error_m,
                                      poseError(desired_cMo, initial_cMo).translation_m + options.divergence_depths * depth);
  Pose cMo = initial_cMo;
  int still = 0, out_of_view = 0;
  FeatureHistory history;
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
    if (!behind) out_of_view = imageCoverage(camera, obs.corners_px) < options.lost_coverage * goal_coverage ? out_of_view + 1 : 0;
    std::optional<StopReason> stop;
    if (behind) stop = StopReason::BehindCamera;
    else if (!std::isfinite(err.translation_m) || err.translation_m > diverged_at)
      stop = StopReason::Diverged;
    else if (done && options.stop_when_converged) stop = StopReason::Converged;
    else if (out_of_view >= options.lost_iterations ||
             history.frozen(options.lost_iterations, options.freeze_change, options.freeze_motion))
      stop = StopReason::TargetLost;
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
    if (renderer) obs.view = (*renderer)(cMo);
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
    history.push(x, step.feature_error, xi.head<3>().norm() / depth + xi.tail<3>().norm(), options.lost_iterations);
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
