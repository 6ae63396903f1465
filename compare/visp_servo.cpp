#include "visp_servo.hpp"

#include <array>
#include <stdexcept>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/visual_features/vpFeatureLuminance.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include "invjac/scene/view.hpp"
#include "invjac/servo/point_laws.hpp"
#include "visp_image.hpp"

namespace invjac {

std::string toString(VispServoKind kind) {
  switch (kind) {
    case VispServoKind::Current: return "visp-ibvs-current";
    case VispServoKind::Desired: return "visp-ibvs-desired";
    case VispServoKind::Mean: return "visp-ibvs-mean";
    case VispServoKind::Luminance: return "visp-photometric";
  }
  return "visp";
}

namespace {

Vector6d toTwist(const vpColVector& v) {
  if (v.size() != 6) throw std::runtime_error("ViSP returned a velocity of size " + std::to_string(v.size()));
  Vector6d xi;
  for (unsigned i = 0; i < 6; ++i) xi(static_cast<Eigen::Index>(i)) = v[i];
  return xi;
}

class VispPointsLaw : public ServoLaw {
 public:
  VispPointsLaw(VispServoKind kind, const ServoContext& context) : kind_(kind), context_(context) {
    if (!context.target) throw std::invalid_argument("ViSP point law: the context has no target");
    const Eigen::VectorXd xd = cornerFeatures(*context.target, context.desired_cMo);
    const std::array<double, 4> zd = cornerDepths(*context.target, context.desired_cMo);
    task_ = std::make_unique<vpServo>();
    task_->setServo(vpServo::EYEINHAND_CAMERA);
    const vpServo::vpServoIteractionMatrixType type = kind == VispServoKind::Current   ? vpServo::CURRENT
                                                      : kind == VispServoKind::Desired ? vpServo::DESIRED
                                                                                       : vpServo::MEAN;
    task_->setInteractionMatrixType(type, vpServo::PSEUDO_INVERSE);
    task_->setLambda(context.lambda);
    for (std::size_t k = 0; k < 4; ++k) {
      const auto i = static_cast<Eigen::Index>(2 * k);
      pd_[k].buildFrom(xd(i), xd(i + 1), zd[k]);
      p_[k].buildFrom(xd(i), xd(i + 1), zd[k]);
      task_->addFeature(p_[k], pd_[k]);
    }
  }
  std::string name() const override { return toString(kind_); }
  Eigen::VectorXd features(const Observation& obs) override { return observedCorners(context_.camera, obs); }
  Vector6d control(const Eigen::VectorXd& x, const Observation& obs) override {
    for (std::size_t k = 0; k < 4; ++k) {
      const auto i = static_cast<Eigen::Index>(2 * k);
      p_[k].buildFrom(x(i), x(i + 1), obs.depths[k]);
    }
    const vpColVector v = task_->computeControlLaw();
    error_ = task_->getError().frobeniusNorm();
    return toTwist(v);
  }
  double featureError() const override { return error_; }
  // vpServo keeps pointers to the features: a copy must build its own task.
  std::unique_ptr<ServoLaw> clone() const override { return std::make_unique<VispPointsLaw>(kind_, context_); }

 private:
  VispServoKind kind_;
  ServoContext context_;
  std::array<vpFeaturePoint, 4> p_, pd_;
  std::unique_ptr<vpServo> task_;
  double error_ = 0;
};

// What every copy of the luminance law shares: the desired feature and the
// constant matrices of its step.
struct LuminanceDesired {
  vpCameraParameters cam;
  double Z = 1;
  vpFeatureLuminance sId;
  vpMatrix Lsd, Hsd, diagHsd, LsdT;
};

class VispLuminanceLaw : public ServoLaw {
 public:
  explicit VispLuminanceLaw(const ServoContext& context) : context_(context) {
    if (!context.target) throw std::invalid_argument("ViSP photometric law: the context has no target");
    auto d = std::make_shared<LuminanceDesired>();
    const PinholeCamera& c = context.camera;
    d->cam.initPersProjWithoutDistortion(c.fx, c.fy, c.cx, c.cy);
    d->Z = context.desired_cMo.translation().z();
    if (!(d->Z > 0)) throw std::invalid_argument("ViSP photometric law: the target centre is not in front of the camera");
    const ViewRenderer renderer(c, *context.target, servoRenderOptions());
    vpImage<unsigned char> Id;
    toVispImage(renderer.render(context.desired_cMo), Id);
    d->sId.init(Id.getHeight(), Id.getWidth(), d->Z);
    d->sId.setCameraParameters(d->cam);
    d->sId.buildFrom(Id);
    d->sId.interaction(d->Lsd);
    d->Hsd = d->Lsd.AtA();
    d->diagHsd.eye(6);
    for (unsigned i = 0; i < 6; ++i) d->diagHsd[i][i] = d->Hsd[i][i];
    d->LsdT = d->Lsd.t();
    desired_ = d;
    initCurrent();
  }
  VispLuminanceLaw(const VispLuminanceLaw& o) : ServoLaw(), context_(o.context_), desired_(o.desired_) { initCurrent(); }

  std::string name() const override { return toString(VispServoKind::Luminance); }
  const PinholeCamera* viewCamera() const override { return &context_.camera; }
  Eigen::VectorXd features(const Observation& obs) override {
    toVispImage(obs.view, I_);
    sI_.buildFrom(I_);
    vpColVector e;
    sI_.error(desired_->sId, e);
    Eigen::VectorXd x(e.size());
    for (unsigned i = 0; i < e.size(); ++i) x(static_cast<Eigen::Index>(i)) = e[i];
    return x;  // I - I* (the law's features are the error itself)
  }
  Vector6d control(const Eigen::VectorXd& x, const Observation&) override {
    ++iteration_;
    const double mu = iteration_ > kGaussNewtonAfter ? 0.0001 : 0.01;
    vpColVector e(static_cast<unsigned>(x.size()));
    for (unsigned i = 0; i < e.size(); ++i) e[i] = x(static_cast<Eigen::Index>(i));
    error_ = x.norm();
    const vpMatrix H = ((mu * desired_->diagHsd) + desired_->Hsd).inverseByLU();
    const vpColVector step = H * (desired_->LsdT * e);
    return toTwist(-kLambda * kSamplingTime * step);
  }
  double featureError() const override { return error_; }
  void reset() override { iteration_ = 0; }
  std::unique_ptr<ServoLaw> clone() const override { return std::make_unique<VispLuminanceLaw>(*this); }

 private:
  static constexpr double kLambda = 30.0, kSamplingTime = 0.04;
  static constexpr int kGaussNewtonAfter = 90;
  void initCurrent() {
    sI_.init(static_cast<unsigned>(context_.camera.height), static_cast<unsigned>(context_.camera.width), desired_->Z);
    vpCameraParameters cam = desired_->cam;  // ViSP takes it by non-const reference
    sI_.setCameraParameters(cam);
  }

  ServoContext context_;
  std::shared_ptr<const LuminanceDesired> desired_;
  vpFeatureLuminance sI_;
  vpImage<unsigned char> I_;
  int iteration_ = 0;
  double error_ = 0;
};

}  // namespace

std::unique_ptr<ServoLaw> makeVispLaw(VispServoKind kind, const ServoContext& context) {
  if (kind == VispServoKind::Luminance) return std::make_unique<VispLuminanceLaw>(context);
  return std::make_unique<VispPointsLaw>(kind, context);
}

}  // namespace invjac
