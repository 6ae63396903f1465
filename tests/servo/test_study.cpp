// Displacement distributions, study poses and the convergence study itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "invjac/core/angles.hpp"
#include "invjac/io/plot.hpp"
#include "invjac/servo/displacement.hpp"
#include "invjac/servo/interaction.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/registry.hpp"
#include "invjac/servo/study.hpp"
#include "invjac/servo/study_merge.hpp"
#include "invjac/servo/study_io.hpp"

namespace invjac {
namespace {

TEST(Displacement, BallDrawsStayInsideTheirRanges) {
  DisplacementDistribution d;
  d.max_rotation_rad = 0.5;
  d.max_translation_m = 0.2;
  d.centre = DisplacementDistribution::Centre::Camera;
  Rng rng(3);
  double max_rot = 0, max_t = 0;
  for (int i = 0; i < 2000; ++i) {
    const Pose p = drawDisplacement(d, rng);
    max_rot = std::max(max_rot, rotationAngle(p.rotation()));
    max_t = std::max(max_t, p.translation().norm());
  }
  EXPECT_LE(max_rot, 0.5 + 1e-12);
  EXPECT_GT(max_rot, 0.45);  // uniform in volume reaches the edge
  EXPECT_LE(max_t, 0.2 + 1e-12);
  EXPECT_GT(max_t, 0.18);
}

TEST(Displacement, OrbitKeepsTheTargetCentreOnTheOpticalAxis) {
  const Pose cdMc = orbitDisplacement(rotationExp(Eigen::Vector3d(0.4, -0.3, 0.2)), Eigen::Vector3d::Zero(), 3.0);
  const Pose cdMo = Pose::fromThetaU(Eigen::Vector3d(0, 0, 3), Eigen::Vector3d::Zero());
  const Eigen::Vector3d centre = (cdMc.inverse() * cdMo).translation();
  EXPECT_NEAR(centre.x(), 0, 1e-12);
  EXPECT_NEAR(centre.y(), 0, 1e-12);
  EXPECT_NEAR(centre.z(), 3, 1e-12);
}

TEST(Displacement, RejectsBadRanges) {
  DisplacementDistribution d;
  EXPECT_THROW(d.validate(), std::invalid_argument);  // all zero
  d.max_rotation_rad = -1;
  EXPECT_THROW(d.validate(), std::invalid_argument);
}

TEST(Study, DisplacementsHaveTheLevelsSizeAndAreReproducible) {
  const StudyLevel tilt{StudyLevel::Kind::Tilt, 30, 0.2}, roll{StudyLevel::Kind::Roll, 180, 0.1};
  const Pose a = studyDisplacement(tilt, 3, 7, 2, 11), b = studyDisplacement(tilt, 3, 7, 2, 11);
  EXPECT_EQ(a.matrix(), b.matrix());
  EXPECT_NEAR(rotationAngle(a.rotation()) / kDegree, 30, 1e-9);
  double rot = 0, trans = 0;
  displacementSize(a, 3, &rot, &trans);
  EXPECT_NEAR(trans, 0.2, 1e-9);
  const Pose r = studyDisplacement(roll, 3, 7, 0, 0);
  EXPECT_NEAR(std::abs(r.rotation()(2, 2)), 1.0, 1e-12);  // about the optical axis
  EXPECT_NE(studyDisplacement(tilt, 3, 7, 2, 12).matrix(), a.matrix());
}

TEST(Study, ParsesLevelsAndRejectsBadOnes) {
  const auto l = parseStudyLevels("tilt:30:0.2,roll:180:0.1");
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[1].kind, StudyLevel::Kind::Roll);
  EXPECT_DOUBLE_EQ(l[0].translation_m, 0.2);
  for (const char* bad : {"", "spin:30:0.1", "tilt:30", "tilt:x:0.1", "tilt:200:0.1", "tilt:30:-1"})
    EXPECT_THROW(parseStudyLevels(bad), std::invalid_argument) << bad;
}

// A small study of the point laws (no rendering: milliseconds).
StudyOptions quickStudy(const char* levels, int trials, int iterations) {
  StudyOptions o;
  o.trials = trials;
  o.levels = parseStudyLevels(levels);
  o.progress = false;
  o.servo.max_iterations = iterations;
  return o;
}

TEST(Study, SameResultWhateverTheThreadCount) {
  const Scenario sc = paperScenario("paper-rot50");
  auto current = makeLaw("ibvs-current", sc.context());
  auto desired = makeLaw("ibvs-desired", sc.context());
  StudyOptions o = quickStudy("tilt:20:0.1,roll:170:0.1", 6, 200);
  o.threads = 1;
  const StudyResult one = runStudy(sc, {current.get(), desired.get()}, o);
  o.threads = 2;
  const StudyResult two = runStudy(sc, {current.get(), desired.get()}, o);
  for (std::size_t l = 0; l < 2; ++l)
    for (std::size_t m = 0; m < 2; ++m) {
      EXPECT_EQ(one.cells[l][m].successes, two.cells[l][m].successes);
      EXPECT_EQ(one.cells[l][m].mean_iterations, two.cells[l][m].mean_iterations);
    }
  EXPECT_EQ(one.cells[0][0].successes, 6);  // small tilts: IBVS always converges
  EXPECT_EQ(one.cells[1][1].successes, 0);  // J⁺ at the goal fails near 180°

  // One row per (level, trial, method), the same whatever the threads, and
  // the rates are the converged outcomes.
  ASSERT_EQ(one.trials.size(), 2u * 6u * 2u);
  for (std::size_t k = 0; k < one.trials.size(); ++k) {
    const StudyTrial &a = one.trials[k], &b = two.trials[k];
    EXPECT_EQ(a.level, b.level);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.outcome, b.outcome);
    EXPECT_EQ(a.final_translation_error_m, b.final_translation_error_m);
    EXPECT_EQ(static_cast<int>(k), (a.level * 6 + a.trial) * 2 + a.method);
    EXPECT_EQ(a.outcome == TrialOutcome::Converged, a.stop_reason == StopReason::Converged);
    if (a.outcome == TrialOutcome::Converged) {
      EXPECT_LT(a.final_translation_error_m, 0.001);
      EXPECT_LT(a.final_rotation_error_deg, 0.1);
    }
    // Initial errors: the level's rotation, and at least the translation drawn.
    EXPECT_NEAR(a.initial_rotation_deg, a.level == 0 ? 20.0 : 170.0, 1e-6);
  }
  // J⁺ at 170°: the classic law's known failure, told apart from a stall.
  for (const StudyTrial& t : one.trials) {
    if (t.level == 1 && t.method == 1) {
      EXPECT_NE(t.outcome, TrialOutcome::StallNearGoal);
    }
  }
}

TEST(Study, LevelsWrittenAsTextReadBackTheSame) {
  std::vector<StudyLevel> levels = defaultRelativeStudyLevels();
  const std::vector<StudyLevel> metres = defaultStudyLevels();
  levels.insert(levels.end(), metres.begin(), metres.end());
  const std::vector<StudyLevel> back = parseStudyLevels(formatStudyLevels(levels));
  ASSERT_EQ(back.size(), levels.size());
  for (std::size_t k = 0; k < levels.size(); ++k) {
    EXPECT_EQ(back[k].kind, levels[k].kind);
    EXPECT_EQ(back[k].rotation_deg, levels[k].rotation_deg);
    EXPECT_EQ(back[k].translation_m, levels[k].translation_m);
    EXPECT_EQ(back[k].translation_rel, levels[k].translation_rel);
  }
  EXPECT_EQ(formatStudyLevels(parseStudyLevels("tilt:30:0.2,roll:180:0.05Z")), "tilt:30:0.2,roll:180:0.05Z");
}

TEST(Study, ShardsSplitTheTrialsAndMergeBackToTheWholeStudy) {
  EXPECT_EQ(parseStudyShard("3/8").index, 2);
  EXPECT_EQ(parseStudyShard("3/8").count, 8);
  for (const char* bad : {"0/3", "4/3", "3", "1/0", "a/b", "1/2/3", "-1/3", ""})
    EXPECT_THROW(parseStudyShard(bad), std::invalid_argument) << bad;

  const Scenario sc = paperScenario("paper-rot50");
  auto mean = makeLaw("ibvs-mean", sc.context());
  auto desired = makeLaw("ibvs-desired", sc.context());
  StudyOptions o = quickStudy("tilt:20:0.03Z,roll:170:0.03Z", 4, 150);
  const StudyResult whole = runStudy(sc, {mean.get(), desired.get()}, o);
  std::vector<StudyResult> shards;
  for (int k : {2, 0, 1}) {
    o.shard = {k, 3};
    shards.push_back(runStudy(sc, {mean.get(), desired.get()}, o));
    EXPECT_LT(shards.back().trials.size(), whole.trials.size());
  }
  const StudyResult merged = mergeStudyShards(shards);
  ASSERT_EQ(merged.trials.size(), whole.trials.size());
  for (std::size_t k = 0; k < whole.trials.size(); ++k) {
    EXPECT_EQ(merged.trials[k].level, whole.trials[k].level);
    EXPECT_EQ(merged.trials[k].trial, whole.trials[k].trial);
    EXPECT_EQ(merged.trials[k].method, whole.trials[k].method);
    EXPECT_EQ(merged.trials[k].final_translation_error_m, whole.trials[k].final_translation_error_m);
    EXPECT_EQ(merged.trials[k].outcome, whole.trials[k].outcome);
  }
  for (std::size_t l = 0; l < 2; ++l)
    for (std::size_t m = 0; m < 2; ++m) {
      EXPECT_EQ(merged.cells[l][m].successes, whole.cells[l][m].successes);
      EXPECT_EQ(merged.cells[l][m].median_translation_error_m, whole.cells[l][m].median_translation_error_m);
    }
  // Not the parts of one study: a missing shard, one given twice, another study.
  EXPECT_THROW(mergeStudyShards({shards[0], shards[1]}), std::invalid_argument);
  EXPECT_THROW(mergeStudyShards({shards[0], shards[0], shards[1]}), std::invalid_argument);
  StudyResult other = shards[2];
  other.seed = 8;
  EXPECT_THROW(mergeStudyShards({shards[0], shards[1], other}), std::invalid_argument);
}

// A cell without a success has no mean iteration count: empty in
// study_rates.csv, null in study.json (not 0, which reads as instant).
TEST(Study, NoSuccessMeansNoMeanIterations) {
  StudyResult r;
  r.levels = parseStudyLevels("tilt:20:0.1");
  r.methods = {"ibvs-current", "ibvs-desired"};
  r.depth_m = 3;
  StudyCell some;
  some.successes = 2, some.trials = 4, some.mean_iterations = 37.5;
  StudyCell none;
  none.trials = 4;
  r.cells = {{some, none}};
  const std::string path = (std::filesystem::temp_directory_path() / "invjac_study_rates.csv").string();
  writeStudyRatesCsv(path, r);
  std::ifstream in(path);
  std::string header, first, second;
  std::getline(in, header), std::getline(in, first), std::getline(in, second);
  std::filesystem::remove(path);
  const auto column = [&](const std::string& row, const std::string& name) {
    std::vector<std::string> h, v;
    std::stringstream hs(header), vs(row);
    for (std::string x; std::getline(hs, x, ',');) h.push_back(x);
    for (std::string x; std::getline(vs, x, ',');) v.push_back(x);
    const auto at = std::find(h.begin(), h.end(), name) - h.begin();
    return static_cast<std::size_t>(at) < v.size() ? v[static_cast<std::size_t>(at)] : std::string("<missing>");
  };
  EXPECT_EQ(column(first, "mean_iterations"), "37.5") << first;
  EXPECT_EQ(column(second, "mean_iterations"), "") << second;
  EXPECT_EQ(column(second, "successes"), "0");
  const nlohmann::json j = studyToJson(r, "test", 4);
  EXPECT_EQ(j["levels"][0]["mean_iterations"]["ibvs-current"], 37.5);
  EXPECT_TRUE(j["levels"][0]["mean_iterations"]["ibvs-desired"].is_null());
}

TEST(Study, RelativeLevelsScaleWithTheDesiredDepth) {
  const auto l = parseStudyLevels("tilt:30:0.05Z,roll:90:0.1");
  ASSERT_EQ(l.size(), 2u);
  EXPECT_DOUBLE_EQ(l[0].translation_rel, 0.05);
  EXPECT_DOUBLE_EQ(l[0].translation_m, 0.0);
  EXPECT_DOUBLE_EQ(l[0].translation(0.4), 0.02);
  EXPECT_DOUBLE_EQ(l[1].translation(0.4), 0.1);
  EXPECT_EQ(l[0].label(), "tilt 30deg 0.05Z");
  for (const char* bad : {"tilt:30:Z", "tilt:30:-0.1Z", "tilt:30:0.1ZZ"})
    EXPECT_THROW(parseStudyLevels(bad), std::invalid_argument) << bad;
  // The relative defaults are the metric defaults at the paper's 3 m.
  const auto metric = defaultStudyLevels(), relative = defaultRelativeStudyLevels();
  ASSERT_EQ(metric.size(), relative.size());
  for (std::size_t k = 0; k < metric.size(); ++k) {
    EXPECT_NEAR(relative[k].translation(3.0), metric[k].translation(3.0), 1e-12);
    const Pose a = studyDisplacement(metric[k], 3.0, 7, 1, 2), b = studyDisplacement(relative[k], 3.0, 7, 1, 2);
    EXPECT_LT((a.matrix() - b.matrix()).norm(), 1e-12);
  }
  // At 1 m the translation is a third.
  double rot = 0, trans = 0;
  displacementSize(studyDisplacement(relative[2], 1.0, 7, 2, 3), 1.0, &rot, &trans);
  EXPECT_NEAR(trans, 0.2 / 3.0, 1e-9);
}

TEST(Study, ImageCoverageAndOutcomes) {
  const PinholeCamera cam(500, 500, 319.5, 239.5, 640, 480);
  // The whole image, half of it, a quarter outside, nothing.
  const Corners full = {Eigen::Vector2d(-0.5, -0.5), {639.5, -0.5}, {639.5, 479.5}, {-0.5, 479.5}};
  EXPECT_NEAR(imageCoverage(cam, full), 1.0, 1e-12);
  const Corners big = {Eigen::Vector2d(-100, -100), {800, -100}, {800, 600}, {-100, 600}};
  EXPECT_NEAR(imageCoverage(cam, big), 1.0, 1e-12);
  const Corners left = {Eigen::Vector2d(-0.5, -0.5), {319.5, -0.5}, {319.5, 479.5}, {-0.5, 479.5}};
  EXPECT_NEAR(imageCoverage(cam, left), 0.5, 1e-12);
  const Corners straddle = {Eigen::Vector2d(-320.5, -0.5), {319.5, -0.5}, {319.5, 479.5}, {-320.5, 479.5}};
  EXPECT_NEAR(imageCoverage(cam, straddle), 0.5, 1e-12);
  const Corners away = {Eigen::Vector2d(1000, 0), {1100, 0}, {1100, 100}, {1000, 100}};
  EXPECT_EQ(imageCoverage(cam, away), 0.0);

  ServoResult r;
  r.steps.resize(1);
  r.steps[0].corners_px = left;
  r.stop_reason = StopReason::Converged;
  EXPECT_EQ(classifyTrial(r, cam, 0.5, 1.0, 0.2, 20), TrialOutcome::Converged);
  r.stop_reason = StopReason::MaxIterations;
  r.final_translation_error_m = 0.03, r.final_rotation_error_deg = 1.5;  // 3 % of Z* = 1 m
  EXPECT_EQ(classifyTrial(r, cam, 0.5, 1.0, 0.2, 20), TrialOutcome::StallNearGoal);
  r.final_translation_error_m = 0.1, r.final_rotation_error_deg = 10;  // halfway
  EXPECT_EQ(classifyTrial(r, cam, 0.5, 1.0, 0.2, 20), TrialOutcome::StallFar);
  r.final_translation_error_m = 0.5, r.final_rotation_error_deg = 30;  // farther than the start
  EXPECT_EQ(classifyTrial(r, cam, 0.5, 1.0, 0.2, 20), TrialOutcome::Diverged);
  r.steps[0].corners_px = away;
  EXPECT_EQ(classifyTrial(r, cam, 0.5, 1.0, 0.2, 20), TrialOutcome::TargetLost);
  r.stop_reason = StopReason::BehindCamera;
  EXPECT_EQ(classifyTrial(r, cam, 0.5, 1.0, 0.2, 20), TrialOutcome::BehindCamera);
}

TEST(Plot, DrawsSeriesAndRejectsEmptyPlots) {
  LinePlot p;
  p.title = "t";
  p.series.push_back({"a", {0, 1, 2}, {1, 3, 2}});
  const cv::Mat img = drawLinePlot(p);
  ASSERT_EQ(img.type(), CV_8UC3);
  // Some pixels carry the first palette colour.
  cv::Mat mask;
  cv::inRange(img, cv::Scalar(170, 110, 20), cv::Scalar(190, 130, 40), mask);
  EXPECT_GT(cv::countNonZero(mask), 50);
  LinePlot empty;
  EXPECT_THROW(drawLinePlot(empty), std::invalid_argument);
}

}  // namespace
}  // namespace invjac
