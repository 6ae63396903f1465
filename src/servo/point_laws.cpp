#include "invjac/servo/point_laws.hpp"

#include <stdexcept>

#include "invjac/core/angles.hpp"
#include "invjac/core/stopwatch.hpp"
#include "invjac/learn/jacobian.hpp"
#include "invjac/servo/interaction.hpp"
#include "invjac/servo/scene_scale.hpp"

namespace invjac {

Eigen::VectorXd cornerFeatures(const PlanarTarget& target, const Pose& cMo) {
  const auto corners = target.corners();
  Eigen::VectorXd x(8);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d Xc = cMo * corners[static_cast<std::size_t>(k)];
    x(2 * k) = Xc.x() / Xc.z();
    x(2 * k + 1) = Xc.y() / Xc.z();
  }
  return x;
}

std::array<double, 4> cornerDepths(const PlanarTarget& target, const Pose& cMo) {
  const auto corners = target.corners();
  std::array<double, 4> z{};
  for (std::size_t k = 0; k < 4; ++k) z[k] = (cMo * corners[k]).z();
  return z;
}

Eigen::VectorXd observedCorners(const PinholeCamera& camera, const Observation& obs) {
  Eigen::VectorXd x(8);
  for (int k = 0; k < 4; ++k) x.segment<2>(2 * k) = camera.pixelToNormalized(obs.corners_px[static_cast<std::size_t>(k)]);
  return x;
}

DisplacementDistribution defaultPointsDistribution(const ServoContext& context) {
  if (!context.target) throw std::invalid_argument("jplus-points: no target");
  const PointsLearningOptions& set = context.points;
  const SceneScale scale = sceneScale(context.camera, *context.target, context.desired_cMo);
  DisplacementDistribution d;
  d.shape = DisplacementDistribution::Shape::Ball;
  d.centre = DisplacementDistribution::Centre::Target;
  // 50° and 1 m on the paper's scene; translations follow the scene (the
  // corners are seen even outside the image, so the whole target counts).
  d.max_rotation_rad = set.max_rotation_deg.value_or(50.0) * kDegree;
  d.max_translation_m = set.max_translation_m.value_or(1.0 * scale.translationFactor(false));
  // One draw in ten also rolls about the optical axis over the full circle:
  // this is what lets the single J⊕ reach the paper's 160° and 180° (see
  // docs/servo.md); a pure ball fails at 180°, a box everywhere.
  d.max_roll_rad = kPi;
  d.roll_fraction = set.roll_fraction.value_or(0.1);
  d.target_depth_m = scale.depth_m;
  return d;
}

PointsLearning defaultPointsLearning(const ServoContext& context) {
  PointsLearning l;
  l.samples = context.points.samples.value_or(1000);
  l.distribution = defaultPointsDistribution(context);
  l.ridge = context.points.ridge.value_or(0.0);
  return l;
}

JPlusPointsLaw::JPlusPointsLaw(const ServoContext& context, const PointsLearning& learning)
    : camera_(context.camera), lambda_(context.lambda) {
  if (!context.target) throw std::invalid_argument("jplus-points: no target");
  const Stopwatch watch;
  const PlanarTarget target = *context.target;
  const Pose cdMo = context.desired_cMo;
  x_star_ = cornerFeatures(target, cdMo);
  const VectorFunction f = [target, cdMo](const Eigen::VectorXd& theta) -> Eigen::VectorXd {
    return cornerFeatures(target, applyTwist(cdMo, theta));
  };
  const FunctionSampler sampler = displacementSampler(learning.distribution);
  LearnOptions options;
  options.samples = learning.samples;
  options.ridge = learning.ridge;
  options.seed = context.seed;
  options.threads = context.threads;
  options.label = "learning J⊕ (points)";
  LearnResult result = learnInverseJacobian(f, Eigen::VectorXd::Zero(6), sampler, options);
  J_ = std::make_shared<const Eigen::MatrixXd>(std::move(result.J));
  diag_ = std::make_shared<const LearnDiagnostics>(std::move(result.diagnostics));
  learn_ms_ = watch.ms();
}

Eigen::VectorXd JPlusPointsLaw::features(const Observation& obs) { return observedCorners(camera_, obs); }

Vector6d JPlusPointsLaw::control(const Eigen::VectorXd& x, const Observation&) {
  const Eigen::VectorXd e = x - x_star_;
  error_ = e.norm();
  return -lambda_ * (*J_ * e);
}

IbvsLaw::IbvsLaw(const ServoContext& context, Matrix which)
    : camera_(context.camera), lambda_(context.lambda), which_(which) {
  if (!context.target) throw std::invalid_argument("ibvs: no target");
  x_star_ = cornerFeatures(*context.target, context.desired_cMo);
  const auto z = cornerDepths(*context.target, context.desired_cMo);
  L_star_ = pointsInteractionMatrix(x_star_, std::vector<double>(z.begin(), z.end()));
  L_star_pinv_ = pseudoInverse(L_star_);
}

std::string IbvsLaw::name() const {
  switch (which_) {
    case Matrix::Current: return "ibvs-current";
    case Matrix::Desired: return "ibvs-desired";
    case Matrix::Mean: return "ibvs-mean";
  }
  return "ibvs";
}

Eigen::VectorXd IbvsLaw::features(const Observation& obs) { return observedCorners(camera_, obs); }

Vector6d IbvsLaw::control(const Eigen::VectorXd& x, const Observation& obs) {
  const Eigen::VectorXd e = x - x_star_;
  error_ = e.norm();
  if (which_ == Matrix::Desired) return -lambda_ * (L_star_pinv_ * e);
  // J_i uses the true current depths (a simulation oracle); a corner
  // behind the camera gives no usable matrix, so the law stops.
  for (double z : obs.depths)
    if (!(z > 0)) return Vector6d::Zero();
  const Eigen::MatrixXd Lc = pointsInteractionMatrix(x, std::vector<double>(obs.depths.begin(), obs.depths.end()));
  const Eigen::MatrixXd L = which_ == Matrix::Current ? Lc : Eigen::MatrixXd(0.5 * (Lc + L_star_));
  return -lambda_ * (pseudoInverse(L) * e);
}

}  // namespace invjac
