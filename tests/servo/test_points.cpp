// The paper's Section III on points: J⊕ against classic IBVS on the paper's scenarios.
#include <gtest/gtest.h>

#include <algorithm>

#include "invjac/learn/learner.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/point_laws.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/scenario.hpp"

namespace invjac {
namespace {

// `divergence_depths`: how far (in desired depths) beyond its start the
// camera may go before the run stops as diverged.
ServoResult run(const std::string& scenario, const std::string& method, double divergence_depths = 2.0) {
  const Scenario sc = paperScenario(scenario);
  auto law = makeLaw(method, sc.context());
  ServoOptions o = sc.servoOptions();
  o.divergence_depths = divergence_depths;
  return runServo(*law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), o);
}

double maxTranslation(const ServoResult& r) {
  double m = 0;
  for (const auto& s : r.steps) m = std::max(m, s.translation_error_m);
  return m;
}

TEST(JPlusPoints, RankOfFeatureDifferencesIsEightNotSix) {
  const Scenario sc = paperScenario("paper-rot50");
  JPlusPointsLaw law(sc.context(), defaultPointsLearning(sc.context()));
  EXPECT_EQ(law.diagnostics().rank, 8);
  EXPECT_EQ(law.inverseJacobian().rows(), 6);
  EXPECT_EQ(law.inverseJacobian().cols(), 8);
}

TEST(JPlusPoints, ConvergesInEveryPaperScenario) {
  for (const auto& name : paperScenarioNames()) {
    const ServoResult r = run(name, "jplus-points");
    EXPECT_TRUE(r.converged()) << name << ": " << toString(r.stop_reason) << ", final " << r.final_translation_error_m << " m, "
                             << r.final_rotation_error_deg << " deg";
    EXPECT_LT(r.final_translation_error_m, 0.001) << name;
    EXPECT_LT(r.final_rotation_error_deg, 0.1) << name;
  }
}

TEST(JPlusPoints, NearlyPureRotationAt50DegreesWhereIbvsTranslates) {
  const double jplus = maxTranslation(run("paper-rot50", "jplus-points"));
  const double current = maxTranslation(run("paper-rot50", "ibvs-current"));
  const double desired = maxTranslation(run("paper-rot50", "ibvs-desired"));
  // Measured: J⊕ strays ~0.12 m off the pure rotation, J_i⁺ and J⁺ ~0.37 m.
  EXPECT_LT(jplus, 0.2);
  EXPECT_GT(current, 0.3);
  EXPECT_GT(desired, 0.3);
  EXPECT_LT(jplus, 0.5 * std::min(current, desired));
}

TEST(Ibvs, ClassicLawsFailAt180Degrees) {
  for (const char* m : {"ibvs-current", "ibvs-desired"}) {
    const ServoResult r = run("paper-rot180", m);
    EXPECT_FALSE(r.converged()) << m;
  }
}

// J_i⁺ with the true depths comes back from 160°, but only after the classic
// camera retreat: 22 m away from a target at 3 m, beyond the loop's bound
// of two desired depths, so by default the run stops as diverged.
TEST(Ibvs, DesiredMatrixFailsAt160AndCurrentDepthsRetreatFar) {
  EXPECT_FALSE(run("paper-rot160", "ibvs-desired").converged());
  const ServoResult bounded = run("paper-rot160", "ibvs-current");
  EXPECT_EQ(bounded.stop_reason, StopReason::Diverged);
  EXPECT_GT(bounded.final_translation_error_m, 6.0);
  const ServoResult unbounded = run("paper-rot160", "ibvs-current", 100.0);
  EXPECT_TRUE(unbounded.converged()) << toString(unbounded.stop_reason);
  EXPECT_GT(maxTranslation(unbounded), 20.0);
}

TEST(Ibvs, ConvergeFromTheComplexScenario) {
  for (const char* m : {"ibvs-current", "ibvs-desired", "ibvs-mean"}) EXPECT_TRUE(run("paper-complex", m).converged()) << m;
}

TEST(JPlusPoints, LearningIsIndependentOfThreadCount) {
  const Scenario sc = paperScenario("paper-rot50");
  ServoContext one = sc.context("", 1), two = sc.context("", 2);
  const PointsLearning pl{300, defaultPointsDistribution(one), 0.0};
  EXPECT_EQ(JPlusPointsLaw(one, pl).inverseJacobian(), JPlusPointsLaw(two, pl).inverseJacobian());
}

}  // namespace
}  // namespace invjac
