#include "invjac/servo/intensity_learning.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace invjac {

std::string toString(IntensityLearningRender render) {
  return render == IntensityLearningRender::FullView ? "full-view" : "points-v1";
}

std::shared_ptr<const SmoothedPointSampler> makeLearningSampler(const PinholeCamera& camera, const PlanarTarget& target,
                                                                const Pose& desired_cMo, double min_blur_px) {
  // Smallest texture-space deviation over a coarse grid of the goal view;
  // learning views come closer (up to about half the depth), so halve it.
  const double blur = std::max(min_blur_px, 0.5);
  double smallest = 1e300;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j) {
      const Eigen::Vector2d p((camera.width - 1) * j / 8.0, (camera.height - 1) * i / 8.0);
      const double s = SmoothedPointSampler::textureSigma(camera, target, desired_cMo, p, blur);
      if (s > 0) smallest = std::min(smallest, s);
    }
  if (!(smallest < 1e300)) smallest = 1.5;
  return std::make_shared<const SmoothedPointSampler>(camera, target, 128.0f, 0.5 * smallest);
}

double samplerDisagreement(const ViewRenderer& renderer, const SmoothedPointSampler& sampler,
                           const IntensityFeatures& features, const Pose& cdMo, const Eigen::MatrixXd& poses) {
  const double sigma = features.layout().blur_sigma_px;
  auto full = [&](const Pose& cMo) { return features.extract(renderer.renderFloat(cMo)); };
  auto points = [&](const Pose& cMo) {
    Eigen::VectorXf v;
    sampler.sample(cMo, features.points(), sigma, v);
    return features.fromSamples(v);
  };
  const Eigen::VectorXd f0 = full(cdMo), s0 = points(cdMo);
  double diff = 0, change = 0;
  for (Eigen::Index k = 0; k < poses.cols(); ++k) {
    const Pose cMo = applyTwist(cdMo, Vector6d(poses.col(k)));
    const Eigen::VectorXd df = full(cMo) - f0;
    diff += (points(cMo) - s0 - df).squaredNorm();
    change += df.squaredNorm();
  }
  return change > 0 ? std::sqrt(diff / change) : 0.0;
}

VectorFunction stageFeatureFunction(IntensityLearningRender render, std::shared_ptr<const ViewRenderer> renderer,
                                    std::shared_ptr<const SmoothedPointSampler> sampler,
                                    std::shared_ptr<const IntensityFeatures> features, const Pose& desired_cMo) {
  if (!features) throw std::invalid_argument("stage features: no feature layout");
  if (render == IntensityLearningRender::FullView) {
    if (!renderer) throw std::invalid_argument("stage features: no renderer");
    return [renderer, features, desired_cMo](const Eigen::VectorXd& theta) -> Eigen::VectorXd {
      return features->extract(renderer->renderFloat(applyTwist(desired_cMo, theta)));
    };
  }
  if (!sampler) throw std::invalid_argument("stage features: no point sampler");
  const double sigma = features->layout().blur_sigma_px;
  return [sampler, features, desired_cMo, sigma](const Eigen::VectorXd& theta) -> Eigen::VectorXd {
    Eigen::VectorXf values;
    sampler->sample(applyTwist(desired_cMo, theta), features->points(), sigma, values);
    return features->fromSamples(values);
  };
}

}  // namespace invjac
