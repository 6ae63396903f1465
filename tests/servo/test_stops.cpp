// Why a servo run stops: converged to 1 mm and 0.1° by the true pose error,
// and the runs that cannot converge stop early and say why (target lost,
// diverged) instead of running out their iterations.
#include <gtest/gtest.h>

#include "invjac/core/angles.hpp"
#include "invjac/servo/image_coverage.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/scenario.hpp"
#include "invjac/servo/scenario_io.hpp"

namespace invjac {
namespace {

ServoResult run(const Scenario& sc, const std::string& method) {
  auto law = makeLaw(method, sc.context());
  return runServo(*law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), sc.servoOptions());
}

TEST(ServoStops, ConvergedMeansUnderAMillimetreAndATenthOfADegree) {
  const Scenario sc = paperScenario("paper-complex");
  for (const char* m : {"ibvs-mean", "jplus-points"}) {
    const ServoResult r = run(sc, m);
    ASSERT_TRUE(r.converged()) << m << ": " << toString(r.stop_reason);
    EXPECT_LT(r.final_translation_error_m, 0.001) << m;
    EXPECT_LT(r.final_rotation_error_deg, 0.1) << m;
    // The stop is the first pose inside the tolerances: the one before was not.
    const ServoStep& before = r.steps[r.steps.size() - 2];
    EXPECT_TRUE(before.translation_error_m >= 0.001 || before.rotation_error_rad >= 0.1 * kDegree) << m;
  }
}

TEST(ServoStops, ToleranceComesFromTheScenario) {
  Scenario sc = paperScenario("paper-complex");
  const ServoResult fine = run(sc, "ibvs-mean");
  sc.converged_translation_m = 0.01, sc.converged_rotation_deg = 1.0;
  const ServoResult coarse = run(sc, "ibvs-mean");
  ASSERT_TRUE(fine.converged());
  ASSERT_TRUE(coarse.converged());
  EXPECT_LT(coarse.iterations, fine.iterations);
  EXPECT_GE(coarse.final_translation_error_m, 0.001);  // stopped as soon as under 1 cm and 1°
}

// ibvs-current from a half turn retreats along the optical axis (the
// classic law's known failure): it is stopped two desired depths beyond
// where it started, not at 100 m or after its 1000 iterations.
TEST(ServoStops, ACameraRunningAwayStopsAsDiverged) {
  const Scenario sc = paperScenario("paper-rot180");
  const ServoResult r = run(sc, "ibvs-current");
  EXPECT_EQ(r.stop_reason, StopReason::Diverged);
  EXPECT_GT(r.final_translation_error_m, 6.0);  // 2 Z* = 6 m beyond the start (0 m)
  EXPECT_LT(r.final_translation_error_m, 100.0);
  EXPECT_LT(r.iterations, 200);
}

// A law that keeps the camera moving sideways: the target leaves the view.
class DriftLaw : public ServoLaw {
 public:
  explicit DriftLaw(Vector6d twist, bool constant_features) : twist_(twist), constant_(constant_features) {}
  std::string name() const override { return "drift"; }
  Eigen::VectorXd features(const Observation& obs) override {
    if (constant_) return Eigen::VectorXd::Constant(8, 1.0);
    Eigen::VectorXd x(8);
    for (int k = 0; k < 4; ++k) x.segment<2>(2 * k) = obs.corners_px[static_cast<std::size_t>(k)];
    return x;
  }
  Vector6d control(const Eigen::VectorXd&, const Observation&) override { return twist_; }
  double featureError() const override { return 1.0; }
  std::unique_ptr<ServoLaw> clone() const override { return std::make_unique<DriftLaw>(*this); }

 private:
  Vector6d twist_;
  bool constant_;
};

TEST(ServoStops, ATargetThatLeavesTheViewStopsAsTargetLost) {
  const Scenario sc = paperScenario("paper-rot50");
  Vector6d sideways = Vector6d::Zero();
  sideways(0) = 0.02;  // 2 cm an iteration along x: three quarters of the 1 m target are out of view after ~110
  DriftLaw law(sideways, false);
  const ServoResult r = runServo(law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), sc.servoOptions());
  EXPECT_EQ(r.stop_reason, StopReason::TargetLost);
  EXPECT_LT(r.iterations, 150);
  EXPECT_LT(imageCoverage(sc.camera, r.steps.back().corners_px),
            0.25 * imageCoverage(sc.camera, projectCorners(sc.camera, *sc.target, sc.desired_cMo)));
}

// The camera rolls about its optical axis (the target stays in view) but
// the features do not change while their error stays: what the law sees
// no longer follows the camera.
TEST(ServoStops, FeaturesThatFreezeWhileTheCameraMovesStopAsTargetLost) {
  const Scenario sc = paperScenario("paper-rot50");
  Vector6d roll = Vector6d::Zero();
  roll(5) = 0.001;
  DriftLaw frozen(roll, true);
  const ServoResult r = runServo(frozen, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), sc.servoOptions());
  EXPECT_EQ(r.stop_reason, StopReason::TargetLost);
  EXPECT_EQ(r.iterations, sc.servoOptions().lost_iterations + 1);
  // The same motion with features that follow the corners is not stopped.
  DriftLaw seeing(roll, false);
  ServoOptions o = sc.servoOptions();
  o.max_iterations = 60;
  EXPECT_EQ(runServo(seeing, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), o).stop_reason,
            StopReason::MaxIterations);
}

TEST(ServoStops, ScenarioFileSetsTheTolerances) {
  const Scenario s = scenarioFromJson(R"({"convergence": {"translation_mm": 5, "rotation_deg": 0.5}})", ".", "x");
  EXPECT_DOUBLE_EQ(s.converged_translation_m, 0.005);
  EXPECT_DOUBLE_EQ(s.servoOptions().converged_rotation_deg, 0.5);
  const Scenario d = scenarioFromJson("{}", ".", "x");
  EXPECT_DOUBLE_EQ(d.servoOptions().converged_translation_m, 0.001);
  EXPECT_DOUBLE_EQ(d.servoOptions().converged_rotation_deg, 0.1);
  for (const char* bad : {R"({"convergence": {"translation_mm": 0}})", R"({"convergence": {"rotation_deg": -1}})"})
    EXPECT_THROW(scenarioFromJson(bad, ".", "x"), std::invalid_argument) << bad;
  EXPECT_THROW(scenarioFromJson(R"({"convergence": {"translation_m": 1}})", ".", "x"), std::runtime_error);
}

}  // namespace
}  // namespace invjac
