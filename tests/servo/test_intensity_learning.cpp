// The stage feature functions learning uses: rendered crops give the whole
// view's features, and the point sampler (with its image-border model)
// stays within the fallback threshold on a target that fills the view.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "invjac/core/angles.hpp"
#include "invjac/servo/displacement.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/intensity_learning.hpp"
#include "invjac/servo/interaction.hpp"
#include "invjac/servo/law.hpp"
#include "invjac/servo/scenario_io.hpp"

namespace invjac {
namespace {

struct CropScene {
  const char* name;
  PinholeCamera camera;  // working camera
  double width_m, height_m;
  Pose goal;
  double blur_px;
};

TEST(StageFeatures, CropGivesTheWholeViewsFeatures) {
  const PlanarTarget target = PlanarTarget::builtin(0.6, 0.45);
  const std::vector<CropScene> scenes = {
      // Target a third of the view: the crop is a small part of it.
      {"small in view", PinholeCamera(160, 160, 159.5, 119.5, 320, 240), 0.6, 0.45,
       Pose::fromThetaU({0, 0, 1.5}, {0, 0, 0}), 8},
      // Target past the image edges: the crop is the whole view, edges replicated.
      {"fills the view", PinholeCamera(435, 435, 79.75, 59.75, 160, 120), 0.6, 0.45,
       Pose::fromThetaU({0, 0, 1.0}, {0, 0, 0}), 6},
      {"oblique, off centre", PinholeCamera(250, 250, 159.5, 119.5, 320, 240), 0.6, 0.45,
       Pose::fromThetaU({0.1, -0.05, 1.2}, {25 * kDegree, 10 * kDegree, 0}), 3}};
  for (const CropScene& s : scenes) {
    auto renderer = std::make_shared<const ViewRenderer>(s.camera, target, servoRenderOptions());
    IntensityLayout layout;
    layout.grid = 12;
    layout.blur_sigma_px = s.blur_px;
    auto features = std::make_shared<const IntensityFeatures>(s.camera, target, s.goal, layout);
    const cv::Rect box = stageCrop(*features);
    EXPECT_GE(box.x, 0) << s.name;
    EXPECT_LE(box.x + box.width, s.camera.width) << s.name;
    const VectorFunction full =
        stageFeatureFunction(IntensityLearningRender::FullView, renderer, nullptr, features, s.goal);
    const VectorFunction crop = stageFeatureFunction(IntensityLearningRender::Crop, renderer, nullptr, features, s.goal);
    for (int k = 0; k < 4; ++k) {
      Eigen::VectorXd theta(6);
      theta << 0.01 * k, -0.02 * k, 0.03 * k, 0.02 * k, -0.01 * k, 0.05 * k;
      const Eigen::VectorXd a = full(theta), b = crop(theta);
      ASSERT_EQ(a.size(), b.size()) << s.name;
      EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-3) << s.name << " theta " << k;
      if (k > 0) {
        EXPECT_GT((a - full(Eigen::VectorXd::Zero(6))).norm(), 0.5) << s.name;  // the poses differ
      }
    }
  }
  EXPECT_THROW(stageFeatureFunction(IntensityLearningRender::Crop, nullptr, nullptr,
                                    std::make_shared<const IntensityFeatures>(
                                        PinholeCamera(250, 250, 159.5, 119.5, 320, 240), target,
                                        Pose::fromThetaU({0, 0, 1}, {0, 0, 0}), IntensityLayout()),
                                    Pose::fromThetaU({0, 0, 1}, {0, 0, 0})),
               std::invalid_argument);
}

// ViSP's Klimt scene (the painting fills the view): every stage of the
// scene-scaled cascade used to stray 9-12 % from the views through the
// image border and fall back to rendered views. With the border model the
// two coarser stages pass the law's own check; the fine one (sigma 3.3 px)
// improves less, its interior samples alone stray 6-7 % (docs/servo.md).
TEST(StageFeatures, SamplerAgreesWithViewsOnATargetThatFillsTheView) {
  ServoContext ctx;
  ctx.camera = PinholeCamera(870, 870, 160, 120, 320, 240);
  ctx.target = std::make_shared<PlanarTarget>(
      PlanarTarget::fromImageFile(std::string(INVJAC_SOURCE_DIR) + "/datasets/servo-heldout/klimt.jpg", 0.6, 0.43));
  ctx.desired_cMo = Pose::fromThetaU({0, 0, 1}, {0, 0, 0});
  const IntensityLawOptions o = intensityOptionsFor(ctx);
  const PinholeCamera cam = downscaledCamera(ctx.camera, o.downscale);
  const ViewRenderer renderer(cam, *ctx.target, servoRenderOptions());
  double min_blur = 1e300;
  for (const auto& s : o.stages) min_blur = std::min(min_blur, s.layout.blur_sigma_px);
  const auto with = makeLearningSampler(cam, *ctx.target, ctx.desired_cMo, min_blur, true);
  const auto without = makeLearningSampler(cam, *ctx.target, ctx.desired_cMo, min_blur, false);
  for (std::size_t k = 0; k < o.stages.size(); ++k) {
    const IntensityFeatures f(cam, *ctx.target, ctx.desired_cMo, o.stages[k].layout);
    // The first 8 draws of the law's check for this stage (checkSampler).
    const Eigen::MatrixXd poses = displacementSampler(stageDistribution(o, o.stages[k], 1.0))
                                      .draw(8, Rng::deriveSeed(ctx.seed, 0xA6EE0000 + k));
    const double gap = samplerDisagreement(renderer, *with, f, ctx.desired_cMo, poses);
    const double gap_before = samplerDisagreement(renderer, *without, f, ctx.desired_cMo, poses);
    std::printf("klimt stage %zu (sigma %.1f px): disagreement %.3f with the border model, %.3f without\n", k + 1,
                o.stages[k].layout.blur_sigma_px, gap, gap_before);
    if (k + 1 < o.stages.size()) {
      EXPECT_LT(gap, kMaxSamplerDisagreement) << "stage " << k;
      EXPECT_LT(gap, 0.7 * gap_before) << "stage " << k;
    } else {
      EXPECT_LT(gap, gap_before) << "stage " << k;
    }
  }
}

// The check looks a second time, on 32 draws, only near its threshold: the
// paper scene's stages are far below it on their first 8; the tilted
// Solvay's fine stage is 8.1 % on its first 8 draws, which alone would send
// it to rendered crops, but 7.3 % over the 1,500 of its learning
// (invjac-learn-servo), and the 32 agree: it learns from the sampler, with
// the same outcome on each of the 220 trials of the scene's study
// (docs/servo.md, "Learning time per held-out scene").
TEST(SamplerCheck, LooksAgainOnlyNearTheThreshold) {
  struct Expected {
    std::string scene;
    std::size_t stage;
    int draws;
    bool fall_back;
  };
  const std::vector<Expected> expected = {{"paper-rot50", 0, 8, false},     {"paper-rot50", 1, 8, false},
                                          {"paper-rot50", 2, 8, false},     {"solvay-tilted30", 2, 32, false},
                                          {"text-wide", 2, 8, true}};
  for (const Expected& e : expected) {
    const Scenario sc = loadScenario(e.scene == "paper-rot50"
                                         ? e.scene
                                         : std::string(INVJAC_SOURCE_DIR) + "/datasets/servo-heldout/" + e.scene + ".json");
    const ServoContext ctx = sc.context();
    const IntensityLawOptions o = intensityOptionsFor(ctx);
    const PinholeCamera cam = downscaledCamera(ctx.camera, o.downscale);
    const ViewRenderer renderer(cam, *ctx.target, servoRenderOptions());
    double min_blur = 1e300;
    for (const auto& s : o.stages) min_blur = std::min(min_blur, s.layout.blur_sigma_px);
    const auto sampler = makeLearningSampler(cam, *ctx.target, ctx.desired_cMo, min_blur);
    const IntensityStageSpec& spec = o.stages[e.stage];
    const IntensityFeatures f(cam, *ctx.target, ctx.desired_cMo, spec.layout);
    const FunctionSampler draws = displacementSampler(stageDistribution(o, spec, planeDepth(ctx.desired_cMo, 0, 0)));
    const SamplerCheck c = checkSampler(renderer, *sampler, f, ctx.desired_cMo, draws, ctx.seed, e.stage);
    std::printf("%s stage %zu: %.1f %% on %d draws\n", e.scene.c_str(), e.stage + 1, 100 * c.disagreement, c.draws);
    EXPECT_EQ(c.draws, e.draws) << e.scene << " stage " << e.stage + 1;
    EXPECT_EQ(c.fallBack(), e.fall_back) << e.scene << " stage " << e.stage + 1 << ": " << c.disagreement;
    if (c.draws == 32) {  // the first look alone would have fallen back
      const Eigen::MatrixXd first = draws.draw(8, Rng::deriveSeed(ctx.seed, 0xA6EE0000 + e.stage));
      EXPECT_GT(samplerDisagreement(renderer, *sampler, f, ctx.desired_cMo, first), kMaxSamplerDisagreement);
    }
  }
}

}  // namespace
}  // namespace invjac
