#pragma once
// Control laws on the 4 target corners: the paper's J⊕ on points (Section
// III) and classic IBVS with the point interaction matrix.
#include <memory>

#include "invjac/learn/learner.hpp"
#include "invjac/servo/displacement.hpp"
#include "invjac/servo/law.hpp"

namespace invjac {

// How jplus-points draws its learning perturbations. The defaults are what
// docs/servo.md found to make the paper's claims hold.
struct PointsLearning {
  int samples = 1000;
  DisplacementDistribution distribution;  // ranges come from the context unless set here
  double ridge = 0.0;
};

// The distribution jplus-points uses for a context (see docs/servo.md): ball
// orbit of 50° and 1 m x SceneScale::translationFactor(false), one draw in
// ten also rolled over ±180°, each overridden by context.points.
DisplacementDistribution defaultPointsDistribution(const ServoContext& context);
// The whole training of jplus-points for a context (1000 samples, no ridge,
// unless context.points says otherwise).
PointsLearning defaultPointsLearning(const ServoContext& context);

// x = the 8 normalized corner coordinates; J⊕ = dTheta dX⁺ learned from
// camera displacements around the desired pose; twist = -lambda J⊕ (x - x*).
class JPlusPointsLaw : public ServoLaw {
 public:
  JPlusPointsLaw(const ServoContext& context, const PointsLearning& learning);
  std::string name() const override { return "jplus-points"; }
  Eigen::VectorXd features(const Observation& obs) override;
  Vector6d control(const Eigen::VectorXd& x, const Observation& obs) override;
  double featureError() const override { return error_; }
  std::unique_ptr<ServoLaw> clone() const override { return std::make_unique<JPlusPointsLaw>(*this); }
  double learnMilliseconds() const override { return learn_ms_; }

  const Eigen::MatrixXd& inverseJacobian() const { return *J_; }
  const LearnDiagnostics& diagnostics() const { return *diag_; }

 private:
  PinholeCamera camera_;
  double lambda_;
  Eigen::VectorXd x_star_;
  std::shared_ptr<const Eigen::MatrixXd> J_;
  std::shared_ptr<const LearnDiagnostics> diag_;
  double learn_ms_ = 0;
  double error_ = 0;
};

// Classic IBVS, twist = -lambda L⁺ (x - x*) with L the stacked point
// interaction matrices at the current depths (J_i⁺), at the desired pose
// (J⁺), or the mean of the two.
class IbvsLaw : public ServoLaw {
 public:
  enum class Matrix { Current, Desired, Mean };
  IbvsLaw(const ServoContext& context, Matrix which);
  std::string name() const override;
  Eigen::VectorXd features(const Observation& obs) override;
  Vector6d control(const Eigen::VectorXd& x, const Observation& obs) override;
  double featureError() const override { return error_; }
  std::unique_ptr<ServoLaw> clone() const override { return std::make_unique<IbvsLaw>(*this); }

 private:
  PinholeCamera camera_;
  double lambda_;
  Matrix which_;
  Eigen::VectorXd x_star_;
  Eigen::MatrixXd L_star_;
  Eigen::MatrixXd L_star_pinv_;  // J⁺ is constant: computed once
  double error_ = 0;
};

// Normalized corner coordinates of an observation.
Eigen::VectorXd observedCorners(const PinholeCamera& camera, const Observation& obs);

}  // namespace invjac
