// The held-out scenes (datasets/servo-heldout): scenes nobody tuned the
// intensity laws on. A few trials only (learning a cascade takes about a
// second, each run a few hundred rendered views); the full study is in
// scripts/make-report.sh. Thresholds are measured (docs/servo.md, "Held-out
// scenes").
#include <gtest/gtest.h>

#include <string>

#include "invjac/servo/interaction.hpp"

#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/scenario_io.hpp"
#include "invjac/servo/study.hpp"

namespace invjac {
namespace {

Scenario heldout(const std::string& name) {
  return loadScenarioFile(std::string(INVJAC_SOURCE_DIR) + "/datasets/servo-heldout/" + name + ".json");
}

ServoResult runFrom(ServoLaw& law, const Scenario& sc, const Pose& initial, int iterations) {
  ServoOptions o;
  o.max_iterations = iterations;
  o.max_translation_error_m = 3.0;
  return runServo(law, sc.camera, *sc.target, sc.desired_cMo, initial, o);
}

// ViSP's photometric-servoing example: the Klimt painting filling the view,
// its start (15°, -5°, 20° and 20 cm back). Measured: jplus-intensity 39
// iterations with fixed ranges, 32 with scene ranges; photometric 41-46.
TEST(HeldOut, KlimtConvergesFromVispsExampleStart) {
  const Scenario sc = heldout("klimt-visp");
  for (const char* method : {"jplus-intensity", "photometric"}) {
    auto law = makeLaw(method, sc.context());
    const ServoResult r = runFrom(*law, sc, sc.initialCMo(), 300);
    EXPECT_TRUE(r.converged()) << method << ": " << toString(r.stop_reason) << ", " << r.final_translation_error_m
                               << " m, " << r.final_rotation_error_deg << " deg";
  }
}

// Small tilts (10° and 1/60 of the depth) on a postcard at 30 cm: the
// converged trials out of 3. Measured over 10 trials: photometric 10/10;
// jplus-intensity 0/10 with the fixed metric ranges (it charged the target:
// 0.4 m of coarse range at 0.3 m), 8/8 once the ranges follow the scene
// (the jplus-intensity threshold is from the scene-derived ranges).
TEST(HeldOut, SmallTiltsOnAPostcard) {
  const Scenario sc = heldout("solvay-postcard");
  auto jplus = makeLaw("jplus-intensity", sc.context());
  auto photo = makeLaw("photometric", sc.context());
  StudyOptions o;
  o.trials = 3;
  o.levels = parseStudyLevels("tilt:10:0.016667Z");
  o.servo.max_iterations = 200;
  o.servo.max_translation_error_m = 3.0;
  o.progress = false;
  const StudyResult r = runStudy(sc, {jplus.get(), photo.get()}, o);
  EXPECT_EQ(r.cells[0][0].successes, 3);
  EXPECT_EQ(r.cells[0][1].successes, 3);
  for (const StudyTrial& t : r.trials) {
    EXPECT_NEAR(t.initial_rotation_deg, 10.0, 1e-6);
    EXPECT_EQ(t.outcome, TrialOutcome::Converged) << r.methods[static_cast<std::size_t>(t.method)] << " trial "
                                                  << t.trial << ": " << toString(t.outcome);
  }
}

// Klimt's coarse disc view looks alike after a half turn (its residual at
// 180° is 0.28x the one at 90°), so from a 180° roll + 3.3 cm the roll
// search either never took the roll (a translation between two of its
// shifts hid it) or flipped its pick by ~180° between iterations, and the
// camera ended behind the target. These are the four starts of the
// 20-trial study (seed 7, level "roll 180deg 0.0333Z") that failed so:
// 0 of 4 converged before, 4 of 4 with the tracked hypothesis and the
// half-step shifts (docs/servo.md, "Klimt's half turn").
TEST(HeldOut, KlimtComesBackFromAHalfTurn) {
  const Scenario sc = heldout("klimt-visp");
  auto law = makeLaw("jplus-intensity", sc.context());
  const std::size_t level = 9;
  const StudyLevel half_turn = defaultRelativeStudyLevels()[level];
  ASSERT_EQ(half_turn.label(), "roll 180deg 0.0333Z");
  for (int trial : {1, 4, 11, 14}) {
    const Pose cdMc = studyDisplacement(half_turn, planeDepth(sc.desired_cMo, 0, 0), 7, static_cast<int>(level), trial);
    const ServoResult r = runFrom(*law, sc, cdMc.inverse() * sc.desired_cMo, 200);
    EXPECT_TRUE(r.converged()) << "trial " << trial << ": " << toString(r.stop_reason) << ", "
                               << r.final_translation_error_m << " m, " << r.final_rotation_error_deg << " deg";
  }
}

// Far refinements on a scene added after they were chosen: the printed
// cover of a real video (POT-210 V25_2) at 0.45 m, the first eight 60°
// tilts of the study in docs/servo.md (seed 7, its fifth level, 0.133 Z*).
// Measured: all 8 converge with the default 4 re-reads; without them
// trial 5 diverges.
TEST(HeldOut, TheRealCoverComesBackFromSixtyDegreeTilts) {
  const Scenario sc = heldout("pot-cover");
  const ServoContext ctx = sc.context();
  IntensityLawOptions o = intensityOptionsFor(ctx);
  const auto refined = makeJPlusIntensityLaw(ctx, o);
  o.far_refinements = 0;
  const auto plain = makeJPlusIntensityLaw(ctx, o);
  const StudyLevel level = parseStudyLevels("tilt:60:0.13333333333333333Z").front();
  const double depth = planeDepth(sc.desired_cMo, 0, 0);
  for (int trial = 0; trial < 8; ++trial) {
    const Pose initial = studyDisplacement(level, depth, 7, 4, trial).inverse() * sc.desired_cMo;
    const ServoResult r = runFrom(*refined, sc, initial, 300);
    EXPECT_TRUE(r.converged()) << "trial " << trial << ": " << toString(r.stop_reason) << ", "
                               << r.final_translation_error_m << " m, " << r.final_rotation_error_deg << " deg";
    if (trial == 5) {
      EXPECT_FALSE(runFrom(*plain, sc, initial, 300).converged());
    }
  }
}

}  // namespace
}  // namespace invjac
