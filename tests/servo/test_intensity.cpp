// J⊕ on intensities (cascade with roll search) and photometric servoing.
#include <gtest/gtest.h>

#include <filesystem>

#include "invjac/scene/view.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/scenario.hpp"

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

TEST(Photometric, ConvergesFromASmallDisplacement) {
  const Scenario sc = paperScenario("paper-rot50");
  IntensityLawOptions o = options();
  o.roll_hypotheses = 0;
  auto law = makePhotometricLaw(sc.context(), o);
  const Pose cdMc = Pose::exp((Vector6d() << 0.03, -0.02, 0.05, 0.04, -0.03, 0.05).finished());
  const ServoResult r = run(*law, sc, cdMc.inverse() * sc.desired_cMo);
  EXPECT_TRUE(r.converged()) << toString(r.stop_reason) << " " << r.final_translation_error_m << " m";
}

TEST(Photometric, FailsAtTheLargeRolls) {
  IntensityLawOptions o = options();
  o.roll_hypotheses = 0;
  for (const char* name : {"paper-rot160", "paper-rot180"}) {
    const Scenario sc = paperScenario(name);
    auto law = makePhotometricLaw(sc.context(), o);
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

}  // namespace
}  // namespace invjac
