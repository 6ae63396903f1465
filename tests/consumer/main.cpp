// A consumer of an installed invjac: learns the inverse of a linear map,
// then tracks a rendered target with the hyperplane tracker.
#include <invjac/learn/learner.hpp>
#include <invjac/scene/target.hpp>
#include <invjac/scene/view.hpp>
#include <invjac/track/tracker.hpp>

#include <cstdio>

// The built-in target (0.5 m square) seen head-on at 2.5 m, then moved
// sideways by 2 cm (about 4 px).
int trackRenderedTarget() {
  const invjac::PinholeCamera camera(500, 500, 159.5, 119.5, 320, 240);
  const invjac::PlanarTarget target = invjac::PlanarTarget::builtin(0.5, 0.5);
  const invjac::ViewRenderer renderer(camera, target);
  const invjac::Pose at(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 2.5));
  const invjac::Pose moved(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.02, 0, 2.5));
  invjac::TrackerLearnOptions config;
  config.samples_per_level = 600;
  config.threads = 1;
  invjac::HyperplaneTracker tracker(config);
  tracker.initialize(renderer.render(at), invjac::projectCorners(camera, target, at));
  const invjac::TrackStep step = tracker.track(renderer.render(moved));
  const double err = invjac::cornerError(step.corners, invjac::projectCorners(camera, target, moved));
  std::printf("consumer: tracked a 4 px shift to %.3f px (%s)\n", err, step.ok() ? "ok" : step.reason.c_str());
  return step.ok() && err < 0.5 ? 0 : 1;
}

int main() {
  Eigen::Matrix2d A;
  A << 2, 1, -1, 3;
  auto f = [&](const Eigen::VectorXd& th) -> Eigen::VectorXd { return A * th; };
  invjac::LearnOptions opt;
  opt.samples = 20;
  const auto r = invjac::learnInverseJacobian(f, Eigen::Vector2d::Zero(), invjac::UniformBoxSampler(Eigen::Vector2d(1, 1)), opt);
  const double err = (r.J * A - Eigen::Matrix2d::Identity()).norm();
  std::printf("consumer: |J A - I| = %.3g\n", err);
  if (err >= 1e-9) return 1;
  return trackRenderedTarget();
}
