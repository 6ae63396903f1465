#pragma once
// How the intensity cascade's J⊕ stages are learned: the feature function
// f(theta) = features of the camera at displacement theta, evaluated either
// by rendering and smoothing the whole working view (exactly what the servo
// loop does online) or by the point sampler, which reads the smoothed view
// only at the stage's pixels straight from the texture (scene/point_sampler.hpp):
// the same features to a tolerance (tests/servo/test_intensity_learning.cpp),
// an order of magnitude cheaper.
#include <memory>
#include <string>

#include "invjac/geometry/camera.hpp"
#include "invjac/geometry/pose.hpp"
#include "invjac/learn/learner.hpp"
#include "invjac/scene/point_sampler.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/servo/intensity_features.hpp"

namespace invjac {

enum class IntensityLearningRender {
  FullView,  // render + GaussianBlur + bilinear, as online
  Points,    // SmoothedPointSampler at the stage's pixels
  // Render + GaussianBlur + bilinear on the part of the view the stage's
  // samples read (their bounding box plus the blur's reach, cut to the
  // image): the same values as FullView, cheaper when the target covers
  // a part of the view. What a stage falls back to when the sampler strays.
  Crop,
};

// Name for cache keys and reports: "full-view", "points-v2" (v2: the
// sampler models the image border), "crop".
std::string toString(IntensityLearningRender render);

// The point sampler for a cascade on `camera` with stages of the given
// smallest blur, fine enough for every view the learning perturbations
// make (texture-space deviation at the goal, halved for closer views).
// model_border = false: without the image-border model (for measurements).
std::shared_ptr<const SmoothedPointSampler> makeLearningSampler(const PinholeCamera& camera, const PlanarTarget& target,
                                                                const Pose& desired_cMo, double min_blur_px,
                                                                bool model_border = true);

// How far the sampler's features are from the rendered views' on `poses`
// perturbations (columns, twists): RMS over samples of the difference of
// their changes from the goal, over the RMS change of the rendered ones.
// The rendered side reads crops (IntensityLearningRender::Crop: the same
// features as whole views). Measured 0.01-0.05 on the paper scene and
// coarse stages, 0.054-0.066 on photographs' fine stages and Klimt filling
// the view (border modelled), 0.073 on the tilted Solvay fine stage, 0.089-0.18
// on thin text strokes (1,500 draws; docs/servo.md, "Learning time per
// held-out scene").
double samplerDisagreement(const ViewRenderer& renderer, const SmoothedPointSampler& sampler,
                           const IntensityFeatures& features, const Pose& desired_cMo, const Eigen::MatrixXd& poses);
// Learning falls back to rendered crops for a stage above this disagreement
// (at 0.054-0.073 learning from the sampler converged as often as from
// rendered views; at 0.095-0.2 on text it did not).
constexpr double kMaxSamplerDisagreement = 0.08;

// The law's check of a stage: the disagreement on the first 8 draws of
// the stage's distribution (seed, stage), or on the first 32 when the 8
// leave it within 2 points of kMaxSamplerDisagreement, where 8 draws alone
// cannot tell (measured: they move by up to 2 points with the draws).
struct SamplerCheck {
  double disagreement;
  int draws;
  bool fallBack() const { return disagreement > kMaxSamplerDisagreement; }
};
SamplerCheck checkSampler(const ViewRenderer& renderer, const SmoothedPointSampler& sampler,
                          const IntensityFeatures& features, const Pose& desired_cMo, const FunctionSampler& draws,
                          std::uint64_t seed, std::size_t stage);

// The pixels Crop renders for `features`: the samples' bounding box grown
// by the blur's kernel radius (OpenCV's, about 4 sigma) and the bilinear
// read's neighbour, cut to the image.
cv::Rect stageCrop(const IntensityFeatures& features);

// f(theta) = stage features seen from applyTwist(desired_cMo, theta).
// Thread-safe (the learner calls it from several threads).
VectorFunction stageFeatureFunction(IntensityLearningRender render, std::shared_ptr<const ViewRenderer> renderer,
                                    std::shared_ptr<const SmoothedPointSampler> sampler,
                                    std::shared_ptr<const IntensityFeatures> features, const Pose& desired_cMo);

}  // namespace invjac
