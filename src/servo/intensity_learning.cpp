#include "invjac/servo/intensity_learning.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace invjac {

std::string toString(IntensityLearningRender render) {
  switch (render) {
    case IntensityLearningRender::FullView: return "full-view";
    case IntensityLearningRender::Points: return "points-v2";
    case IntensityLearningRender::Crop: return "crop";
  }
  return "?";
}

cv::Rect stageCrop(const IntensityFeatures& features) {
  const PinholeCamera& c = features.camera();
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Eigen::Vector2d& p : features.points())
    x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  // GaussianBlur's float kernel has ksize = round(8 sigma + 1) | 1 taps: radius ksize / 2.
  const double sigma = features.layout().blur_sigma_px;
  const int radius = sigma > 0 ? (static_cast<int>(std::lround(8 * sigma + 1)) | 1) / 2 : 0;
  const int pad = radius + 2;  // + the bilinear read's neighbour, + rounding
  const int left = std::max(0, static_cast<int>(std::floor(x0)) - pad);
  const int top = std::max(0, static_cast<int>(std::floor(y0)) - pad);
  const int right = std::min(c.width - 1, static_cast<int>(std::ceil(x1)) + pad);
  const int bottom = std::min(c.height - 1, static_cast<int>(std::ceil(y1)) + pad);
  return {left, top, right - left + 1, bottom - top + 1};
}

std::shared_ptr<const SmoothedPointSampler> makeLearningSampler(const PinholeCamera& camera, const PlanarTarget& target,
                                                                const Pose& desired_cMo, double min_blur_px,
                                                                bool model_border) {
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
  return std::make_shared<const SmoothedPointSampler>(camera, target, 128.0f, 0.5 * smallest, model_border);
}

namespace {

// Crop's features: render the crop, smooth it, read the samples.
class CropFeatures {
 public:
  explicit CropFeatures(const IntensityFeatures& features)
      : box_(stageCrop(features)), local_(features.points()), sigma_(features.layout().blur_sigma_px) {
    for (Eigen::Vector2d& p : local_) p -= Eigen::Vector2d(box_.x, box_.y);
  }

  Eigen::VectorXd operator()(const ViewRenderer& renderer, const IntensityFeatures& features, const Pose& cMo) const {
    const cv::Mat crop = renderer.renderFloat(cMo, box_);
    cv::Mat smoothed = crop;
    if (sigma_ > 0) cv::GaussianBlur(crop, smoothed, cv::Size(0, 0), sigma_, sigma_, cv::BORDER_REPLICATE);
    Eigen::VectorXf values;
    sampleBilinear(smoothed, local_, values);
    return features.fromSamples(values);
  }

 private:
  cv::Rect box_;
  std::vector<Eigen::Vector2d> local_;
  double sigma_;
};

// The sums of samplerDisagreement over poses' columns, added to in order so
// that a check can go on from where it stopped.
class DisagreementSums {
 public:
  DisagreementSums(const ViewRenderer& renderer, const SmoothedPointSampler& sampler,
                   const IntensityFeatures& features, const Pose& cdMo)
      : renderer_(renderer), sampler_(sampler), features_(features), cdMo_(cdMo), crop_(features),
        f0_(rendered(cdMo)), s0_(points(cdMo)) {}

  void add(const Eigen::MatrixXd& poses) {
    for (Eigen::Index k = 0; k < poses.cols(); ++k) {
      const Pose cMo = applyTwist(cdMo_, Vector6d(poses.col(k)));
      const Eigen::VectorXd df = rendered(cMo) - f0_;
      diff_ += (points(cMo) - s0_ - df).squaredNorm();
      change_ += df.squaredNorm();
    }
  }
  double ratio() const { return change_ > 0 ? std::sqrt(diff_ / change_) : 0.0; }

 private:
  Eigen::VectorXd rendered(const Pose& cMo) const { return crop_(renderer_, features_, cMo); }
  Eigen::VectorXd points(const Pose& cMo) const {
    Eigen::VectorXf v;
    sampler_.sample(cMo, features_.points(), features_.layout().blur_sigma_px, v);
    return features_.fromSamples(v);
  }

  const ViewRenderer& renderer_;
  const SmoothedPointSampler& sampler_;
  const IntensityFeatures& features_;
  Pose cdMo_;
  CropFeatures crop_;
  Eigen::VectorXd f0_, s0_;
  double diff_ = 0, change_ = 0;
};

}  // namespace

double samplerDisagreement(const ViewRenderer& renderer, const SmoothedPointSampler& sampler,
                           const IntensityFeatures& features, const Pose& cdMo, const Eigen::MatrixXd& poses) {
  DisagreementSums sums(renderer, sampler, features, cdMo);
  sums.add(poses);
  return sums.ratio();
}

SamplerCheck checkSampler(const ViewRenderer& renderer, const SmoothedPointSampler& sampler,
                          const IntensityFeatures& features, const Pose& desired_cMo, const FunctionSampler& draws,
                          std::uint64_t seed, std::size_t stage) {
  // Each draw comes from its own stream: the first 8 of 32 are the 8.
  const Eigen::MatrixXd poses = draws.draw(32, Rng::deriveSeed(seed, 0xA6EE0000 + stage));
  DisagreementSums sums(renderer, sampler, features, desired_cMo);
  sums.add(poses.leftCols(8));
  SamplerCheck c{sums.ratio(), 8};
  if (std::abs(c.disagreement - kMaxSamplerDisagreement) < 0.02) {
    sums.add(poses.rightCols(24));
    c = {sums.ratio(), 32};
  }
  return c;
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
  if (render == IntensityLearningRender::Crop) {
    if (!renderer) throw std::invalid_argument("stage features: no renderer");
    // Where the crop's edge is the image's, BORDER_REPLICATE repeats the
    // same pixels as on the whole view; elsewhere no sample's kernel reaches it.
    auto crop = std::make_shared<const CropFeatures>(*features);
    return [renderer, features, desired_cMo, crop](const Eigen::VectorXd& theta) -> Eigen::VectorXd {
      return (*crop)(*renderer, *features, applyTwist(desired_cMo, theta));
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
