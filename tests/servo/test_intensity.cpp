// J⊕ on intensities (cascade with roll search) and photometric servoing.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "invjac/scene/view.hpp"
#include "invjac/core/angles.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/scenario.hpp"
#include "invjac/servo/study.hpp"

namespace invjac {
namespace {

// The measured default cascade. It is not shrunk under sanitizers
// (INVJAC_SANITIZED): halving its perturbations or rendering quarter-size
// views already loses paper scenarios, so the assertions would change.
IntensityLawOptions options() { return defaultIntensityOptions(); }

const IntensityCascadeLaw& learnedLaw() {
  static const std::unique_ptr<IntensityCascadeLaw> law = [] {
    const Scenario sc = paperScenario("paper-rot50");
    return makeJPlusIntensityLaw(sc.context(), options());
  }();
  return *law;
}

ServoResult run(ServoLaw& law, const Scenario& sc, const Pose& initial) {
  ServoOptions o;
  o.max_iterations = 300;
  auto copy = law.clone();
  return runServo(*copy, sc.camera, *sc.target, sc.desired_cMo, initial, o);
}

// One test for both properties: each test runs in its own process, and the
// learning (6000 rendered views) is the expensive part, 70 s under ASan.
TEST(JPlusIntensity, ConvergesInEveryPaperScenarioAndStaysAtTheGoal) {
  for (const auto& name : paperScenarioNames()) {
    const Scenario sc = paperScenario(name);
    auto law = learnedLaw().clone();
    const ServoResult r = run(*law, sc, sc.initialCMo());
    EXPECT_TRUE(r.converged()) << name << ": " << toString(r.stop_reason) << ", final " << r.final_translation_error_m << " m, "
                             << r.final_rotation_error_deg << " deg";
    EXPECT_LT(r.iterations, 100) << name;  // measured 23-49
  }

  // At the goal the control is zero and the finest stage is in charge.
  const Scenario sc = paperScenario("paper-rot50");
  auto law = learnedLaw().clone();
  Observation obs;
  const ViewRenderer renderer(*law->viewCamera(), *sc.target, servoRenderOptions());
  obs.view = renderer.renderFloat(sc.desired_cMo);
  const Vector6d xi = law->control(law->features(obs), obs);
  EXPECT_LT(xi.norm(), 1e-9);
  EXPECT_EQ(static_cast<const IntensityCascadeLaw&>(*law).lastStage(), 2);
}

std::unique_ptr<IntensityCascadeLaw> photometricLaw(const Scenario& sc) {
  IntensityLawOptions o = options();
  o.roll_hypotheses = 0;
  return makePhotometricLaw(sc.context(), o);
}

// A few centimetres and degrees from the goal.
Pose smallStart(const Scenario& sc) {
  const Pose cdMc = Pose::exp((Vector6d() << 0.03, -0.02, 0.05, 0.04, -0.03, 0.05).finished());
  return cdMc.inverse() * sc.desired_cMo;
}

TEST(Photometric, ConvergesFromASmallDisplacement) {
  const Scenario sc = paperScenario("paper-rot50");
  auto law = photometricLaw(sc);
  const ServoResult r = run(*law, sc, smallStart(sc));
  EXPECT_TRUE(r.converged()) << toString(r.stop_reason) << " " << r.final_translation_error_m << " m";
}

// The second renderer's views (supersampled rays, bicubic texture reads),
// the goal view taken with it too: the law built on ViewRenderer's views
// still reaches the goal to the millimetre.
TEST(Photometric, ConvergesOnRayCastViews) {
  const Scenario sc = paperScenario("paper-rot50");
  auto law = photometricLaw(sc);
  ServoOptions so = sc.servoOptions();
  so.max_iterations = 300;
  so.views = ServoViews::Raycast;
  so.raycast_supersampling = 2;
  const ServoResult r = runServo(*law, sc.camera, *sc.target, sc.desired_cMo, smallStart(sc), so);
  EXPECT_TRUE(r.converged()) << toString(r.stop_reason) << " " << r.final_translation_error_m << " m";
  EXPECT_LT(r.final_translation_error_m, 0.001);
}

// A camera turned about its centre (a pan and a roll) sees the goal view
// warped: the grid read through the same turn gives the goal's features
// back, and matches far better than the unturned grid.
TEST(IntensityFeatures, AGridTurnedWithTheCameraReadsTheGoalFeatures) {
  const Scenario sc = paperScenario("paper-rot50");
  const PinholeCamera cam = downscaledCamera(sc.camera, 2);
  IntensityLayout layout;
  layout.grid = 16;
  layout.blur_sigma_px = 8;
  layout.roll_disc = true;
  const IntensityFeatures f(cam, *sc.target, sc.desired_cMo, layout);
  const ViewRenderer renderer(cam, *sc.target, servoRenderOptions());
  const Eigen::VectorXd x_star = f.extract(renderer.renderFloat(sc.desired_cMo));
  const Eigen::Matrix3d turn = rotationExp(Eigen::Vector3d(0.08, -0.05, 0)) * rotationExp(Eigen::Vector3d(0, 0, 0.5));
  // cMv = turn, v the desired camera.
  const Pose cMo = Pose(turn, Eigen::Vector3d::Zero()) * sc.desired_cMo;
  const cv::Mat smoothed = f.smooth(renderer.renderFloat(cMo));
  std::vector<bool> inside;
  const Eigen::VectorXd x = f.sampleTurned(smoothed, turn, &inside);
  double e = 0, change = 0;
  int n = 0;
  for (Eigen::Index k = 0; k < x.size(); ++k)
    if (inside[static_cast<std::size_t>(k)]) e += (x(k) - x_star(k)) * (x(k) - x_star(k)), ++n;
  ASSERT_GT(n, x.size() / 2);
  const Eigen::VectorXd unturned = f.sample(smoothed);
  change = (unturned - x_star).squaredNorm() / static_cast<double>(x.size());
  // Measured 2e-4: the renderer's filtering differs a little between the views.
  EXPECT_LT(e / n, 0.002 * change);
  EXPECT_LT(f.turnMatch(smoothed, x_star, turn), 0.002 * f.turnMatch(smoothed, x_star, Eigen::Matrix3d::Identity()));
}

TEST(Photometric, FailsAtTheLargeRolls) {
  for (const char* name : {"paper-rot160", "paper-rot180"}) {
    const Scenario sc = paperScenario(name);
    auto law = photometricLaw(sc);
    EXPECT_FALSE(run(*law, sc, sc.initialCMo()).converged()) << name;
  }
}

TEST(JPlusIntensity, SecondRunLoadsTheCache) {
  const Scenario sc = paperScenario("paper-rot50");
  const std::string dir = std::string(INVJAC_BINARY_DIR) + "/servo-test-cache";
  std::filesystem::remove_all(dir);
  IntensityLawOptions o;
  IntensityStageSpec s;
  s.layout.grid = 8;
  s.samples = 60;
  o.stages = {s};
  const auto first = makeJPlusIntensityLaw(sc.context(dir), o);
  const auto second = makeJPlusIntensityLaw(sc.context(dir), o);
  EXPECT_GT(first->learnMilliseconds(), 0);
  EXPECT_EQ(second->learnMilliseconds(), 0);
  EXPECT_EQ(*first->stages()[0].C, *second->stages()[0].C);
  o.stages[0].samples = 61;  // anything that changes the result changes the key
  EXPECT_GT(makeJPlusIntensityLaw(sc.context(dir), o)->learnMilliseconds(), 0);
  std::filesystem::remove_all(dir);
}

// Far refinements: the paper scene's 60° tilts, the first six starts of
// that level in the studies of docs/servo.md (seed 7, the fourth level,
// 0.133 Z*). Measured: without them the law converges from 4 of them (2
// end behind the camera), with the default 4 re-reads all 6 converge.
TEST(JPlusIntensity, FarRefinementsBringSixtyDegreeTiltsIn) {
  const Scenario sc = paperScenario("paper-rot50");
  const ServoContext ctx = sc.context();
  IntensityLawOptions o = intensityOptionsFor(ctx);
  EXPECT_EQ(o.far_refinements, 4);
  const auto refined = makeJPlusIntensityLaw(ctx, o);
  o.far_refinements = 0;
  const auto plain = makeJPlusIntensityLaw(ctx, o);
  const StudyLevel level = parseStudyLevels("tilt:60:0.13333333333333333Z").front();
  int plain_in = 0, refined_in = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const Pose cdMc = studyDisplacement(level, 3.0, 7, 3, trial);
    const Pose initial = cdMc.inverse() * sc.desired_cMo;
    plain_in += run(*plain, sc, initial).converged() ? 1 : 0;
    const ServoResult r = run(*refined, sc, initial);
    EXPECT_TRUE(r.converged()) << "trial " << trial << ": " << toString(r.stop_reason) << ", "
                               << r.final_translation_error_m << " m, " << r.final_rotation_error_deg << " deg";
    refined_in += r.converged() ? 1 : 0;
  }
  std::printf("paper 60 deg tilts: %d of 6 converge, %d with far refinements\n", plain_in, refined_in);
  EXPECT_GT(refined_in, plain_in);
}

}  // namespace
}  // namespace invjac
