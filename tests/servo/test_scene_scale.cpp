// Learning ranges that follow the scene (servo/scene_scale.hpp).
#include <gtest/gtest.h>

#include "invjac/core/angles.hpp"
#include "invjac/servo/intensity_features.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/point_laws.hpp"
#include "invjac/servo/scene_scale.hpp"
#include "invjac/servo/scenario.hpp"

namespace invjac {
namespace {

ServoContext context(const PinholeCamera& cam, double w, double h, double depth) {
  ServoContext c;
  c.camera = cam;
  c.target = std::make_shared<const PlanarTarget>(PlanarTarget::builtin(w, h));
  c.desired_cMo = Pose::fromThetaU(Eigen::Vector3d(0, 0, depth), Eigen::Vector3d::Zero());
  return c;
}

TEST(SceneScale, ThePaperSceneIsTheReference) {
  const ServoContext c = paperScenario("paper-rot50").context();
  const SceneScale s = sceneScale(c.camera, *c.target, c.desired_cMo);
  EXPECT_NEAR(s.depth_m, 3, 1e-12);
  EXPECT_NEAR(s.target_extent, 1.0 / 6, 1e-12);
  EXPECT_NEAR(s.visible_extent, 1.0 / 6, 1e-12);
  EXPECT_NEAR(s.translationFactor(true), 1, 1e-12);
  EXPECT_NEAR(s.pixelFactor(250), 1, 1e-12);
  // So the scene-derived options are the measured defaults.
  const IntensityLawOptions o = intensityOptionsFor(c), d = defaultIntensityOptions();
  ASSERT_EQ(o.stages.size(), d.stages.size());
  for (std::size_t k = 0; k < d.stages.size(); ++k) {
    EXPECT_NEAR(o.stages[k].max_translation_m, d.stages[k].max_translation_m, 1e-12);
    EXPECT_NEAR(o.stages[k].layout.blur_sigma_px, d.stages[k].layout.blur_sigma_px, 1e-12);
  }
  EXPECT_NEAR(defaultPointsDistribution(c).max_translation_m, 1.0, 1e-12);
  EXPECT_NEAR(defaultPointsDistribution(c).max_rotation_rad, 50 * kDegree, 1e-12);
}

TEST(SceneScale, TranslationsFollowDepthAndApparentSize) {
  const PinholeCamera paper;
  // The paper's scene shrunk ten times: same views, a tenth of the translations.
  const ServoContext small = context(paper, 0.1, 0.1, 0.3);
  EXPECT_NEAR(defaultPointsDistribution(small).max_translation_m, 0.1, 1e-12);
  EXPECT_NEAR(intensityOptionsFor(small).stages[0].max_translation_m, 0.04, 1e-12);
  EXPECT_NEAR(intensityOptionsFor(small).stages[0].layout.blur_sigma_px, 8, 1e-9);  // same image
  // A quarter of the paper's apparent size at twice its depth: half the
  // translations (2 x 0.25), a quarter of its pixels.
  const ServoContext far = context(paper, 0.5, 0.5, 6.0);
  EXPECT_NEAR(defaultPointsDistribution(far).max_translation_m, 0.5, 1e-12);
  EXPECT_NEAR(intensityOptionsFor(far).stages[2].max_translation_m, 0.025, 1e-12);
  EXPECT_NEAR(intensityOptionsFor(far).stages[2].layout.blur_sigma_px, 0.5, 1e-9);  // a quarter of the pixels
  // A target larger in the image than the paper's: depth alone.
  const ServoContext close = context(paper, 0.15, 0.1, 0.2);
  EXPECT_NEAR(defaultPointsDistribution(close).max_translation_m, 0.2 / 3, 1e-12);
  // Rotations orbit the target: degrees whatever the scene.
  EXPECT_NEAR(intensityOptionsFor(close).stages[0].max_rotation_deg, 40, 1e-12);
}

TEST(SceneScale, OnlyTheVisiblePartCountsForIntensities) {
  // ViSP's photometric scene: a 0.6 x 0.43 m painting at 1 m fills a 320x240
  // image with f = 870.
  const ServoContext klimt = context(PinholeCamera(870, 870, 160, 120, 320, 240), 0.6, 0.43, 1.0);
  const SceneScale s = sceneScale(klimt.camera, *klimt.target, klimt.desired_cMo);
  EXPECT_NEAR(s.target_extent, 0.5 * std::sqrt(0.6 * 0.43), 1e-12);
  EXPECT_NEAR(s.visible_extent, 0.5 * std::sqrt(320.0 / 870 * 240.0 / 870), 1e-12);
  EXPECT_NEAR(defaultPointsDistribution(klimt).max_translation_m, 1.0 / 3, 1e-12);
  EXPECT_NEAR(intensityOptionsFor(klimt).stages[0].max_translation_m, 0.4 / 3 * s.visible_extent * 6, 1e-12);
  // The working view (160x120, f = 435) shows 69 px of half-size: the blur grows with it.
  EXPECT_NEAR(intensityOptionsFor(klimt).stages[0].layout.blur_sigma_px, 8 * s.visible_extent * 435 / (250.0 / 6), 1e-9);
  EXPECT_NEAR(s.pixelFactor(435), 1.66, 0.01);
}

TEST(IntensityLayout, GridCoversTheVisiblePartAndTheRollDiscStaysInTheImage) {
  const PinholeCamera cam(435, 435, 79.75, 59.75, 160, 120);  // ViSP's scene's working view
  const PlanarTarget target = PlanarTarget::builtin(0.6, 0.43);
  const Pose cdMo = Pose::fromThetaU(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero());
  IntensityLayout l;
  l.grid = 16;
  const IntensityFeatures full(cam, target, cdMo, l);
  EXPECT_EQ(full.size(), 256);  // every sample of the grid sees the target
  EXPECT_FALSE(full.rollSafe());
  l.roll_disc = true;
  const IntensityFeatures disc(cam, target, cdMo, l);
  EXPECT_TRUE(disc.rollSafe());
  EXPECT_GT(disc.size(), 100);  // the disc inscribed in the 160x120 view
  EXPECT_LT(disc.size(), 200);
  for (double roll = 0; roll < 2 * kPi; roll += 0.3) {
    const double c = std::cos(roll), s = std::sin(roll);
    for (const Eigen::Vector2d& p : disc.points()) {
      const Eigen::Vector2d q = cam.pixelToNormalized(p);
      EXPECT_TRUE(cam.contains(cam.normalizedToPixel(Eigen::Vector2d(c * q.x() - s * q.y(), s * q.x() + c * q.y()))));
    }
  }
  // A target inside the view keeps its grid and is roll-safe as it is.
  const IntensityFeatures paper(downscaledCamera(PinholeCamera(), 2), PlanarTarget::builtin(),
                                Pose::fromThetaU(Eigen::Vector3d(0, 0, 3), Eigen::Vector3d::Zero()), l);
  EXPECT_EQ(paper.size(), 256);
  EXPECT_TRUE(paper.rollSafe());
}

TEST(SceneScale, ObliqueViewsAndBadPoses) {
  ServoContext c = context(PinholeCamera(), 1.0, 1.0, 3.0);
  c.desired_cMo = Pose::fromThetaU(Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(60 * kDegree, 0, 0));
  const SceneScale s = sceneScale(c.camera, *c.target, c.desired_cMo);
  EXPECT_NEAR(s.depth_m, 3, 1e-12);
  EXPECT_LT(s.target_extent, 1.0 / 6);  // foreshortened
  EXPECT_GT(s.target_extent, 0.5 / 6);
  c.desired_cMo = Pose::fromThetaU(Eigen::Vector3d(0, 0, -3), Eigen::Vector3d::Zero());
  EXPECT_THROW(sceneScale(c.camera, *c.target, c.desired_cMo), std::invalid_argument);
}

}  // namespace
}  // namespace invjac
