// A servo run's outputs: the summary names its stop reason as the JSON and
// CSV files always have, and the trajectory has a row per iteration.
#include <gtest/gtest.h>

#include "../common/temp_dir.hpp"
#include "invjac/io/csv.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/result_io.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/scenario.hpp"

namespace invjac {
namespace {

ServoResult run(int max_iterations) {
  const Scenario sc = paperScenario("paper-rot50");
  auto law = makeLaw("ibvs-mean", sc.context());
  ServoOptions o;
  o.max_iterations = max_iterations;
  return runServo(*law, sc.camera, *sc.target, sc.desired_cMo, sc.initialCMo(), o);
}

TEST(ServoResultIo, StopReasonsKeepTheirNames) {
  EXPECT_EQ(toString(StopReason::Converged), "converged");
  EXPECT_EQ(toString(StopReason::MaxIterations), "max_iterations");
  EXPECT_EQ(toString(StopReason::BehindCamera), "behind_camera");
  EXPECT_EQ(toString(StopReason::Diverged), "diverged");
  EXPECT_EQ(toString(StopReason::TargetLost), "target_lost");
  EXPECT_EQ(toString(StopReason::Stalled), "stalled");
  EXPECT_EQ(toString(StopReason::Interrupted), "interrupted");
}

TEST(ServoResultIo, SummaryAndTrajectoryDescribeTheRun) {
  const ServoResult done = run(300), cut = run(2);
  ASSERT_TRUE(done.converged());
  EXPECT_EQ(cut.stop_reason, StopReason::MaxIterations);
  EXPECT_FALSE(cut.converged());
  const nlohmann::json j = toJson(done);
  EXPECT_EQ(j.at("stop_reason"), "converged");
  EXPECT_EQ(j.at("converged"), true);
  EXPECT_EQ(j.at("iterations"), done.iterations);
  EXPECT_EQ(toJson(cut).at("stop_reason"), "max_iterations");

  const testing::TempDir tmp("servo_result_io");
  writeTrajectoryCsv(tmp / "trajectory.csv", done);
  const CsvTable t = readCsv(tmp / "trajectory.csv");
  EXPECT_EQ(t.header.front(), "iteration");
  EXPECT_EQ(t.header.back(), "wz");
  ASSERT_EQ(t.rows.size(), done.steps.size());
  EXPECT_EQ(parseNumber(t.rows.back()[t.column("translation_error_m")], "t"), done.steps.back().translation_error_m);
}

}  // namespace
}  // namespace invjac
