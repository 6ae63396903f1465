// The cascade of learned predictors: one pass recovers a known displacement,
// the composition sign is right, and the loss test fires when it should.
#include <gtest/gtest.h>

#include "invjac/core/random.hpp"
#include "invjac/track/tracker.hpp"
#include "synthetic.hpp"

namespace invjac {
namespace {

using testing::offsetQuad;

TrackerLearnOptions quietConfig() {
  TrackerLearnOptions c;
  c.progress = false;
  c.threads = 2;
  return c;
}

// The spec's composition test: a frame that is the template warped by a
// known corner displacement inside the learned range is recovered by one
// pass of the cascade to under 0.5 px corner error.
TEST(Cascade, OnePassRecoversKnownDisplacement) {
  const Corners q0 = exampleQuad();
  const cv::Mat frame0 = texturedFrame(q0);
  HyperplaneTracker tracker(quietConfig());
  tracker.initialize(frame0, q0);
  const HyperplaneTracker& t = tracker;

  Rng rng(7);
  const int trials = testing::sanitized() ? 3 : 10;
  for (int trial = 0; trial < trials; ++trial) {
    Eigen::Matrix<double, 8, 1> d;
    for (int i = 0; i < 8; ++i) d(i) = rng.uniform(-30.0, 30.0);  // 15 % of the 200 px template
    const Corners truth = offsetQuad(q0, d);
    const cv::Mat frame = texturedFrame(truth);
    const WarpState start = t.warp().fromCorners(q0);
    EXPECT_GT(cornerError(t.warp().imageCorners(start), truth), 10.0);
    const WarpState s = t.align(frame, start).state;
    EXPECT_LT(cornerError(t.warp().imageCorners(s), truth), 0.5) << "trial " << trial;
  }
}

// The composition sign: a single iteration of the finest predictor moves the
// estimate towards the truth for a small pure translation (a wrong sign
// moves it away: after > before). One linear step over a range of +-10 px
// leaves 37-40 % of a 5 px error, whatever the learning seed.
TEST(Cascade, UpdateMovesTowardsTheTruth) {
  const Corners q0 = exampleQuad();
  TrackerLearnOptions c = quietConfig();
  c.ranges = {0.05};
  TrackOptions o;
  o.cascade.iterations = 1;
  HyperplaneTracker tracker(c, o);
  tracker.initialize(texturedFrame(q0), q0);
  Eigen::Matrix<double, 8, 1> d;
  d << 4, -3, 4, -3, 4, -3, 4, -3;
  const Corners truth = offsetQuad(q0, d);
  const WarpState s = tracker.align(texturedFrame(truth), tracker.warp().fromCorners(q0)).state;
  const double before = cornerError(q0, truth);
  const double after = cornerError(tracker.warp().imageCorners(s), truth);
  EXPECT_LT(after, 0.5 * before);
}

TEST(Cascade, GainAndBiasDoNotMatterWithNormalisation) {
  const Corners q0 = exampleQuad();
  HyperplaneTracker tracker(quietConfig());
  tracker.initialize(texturedFrame(q0), q0);
  Eigen::Matrix<double, 8, 1> d;
  d << 6, 5, 8, 3, 7, 6, 5, 2;
  const Corners truth = offsetQuad(q0, d);
  cv::Mat frame = texturedFrame(truth);
  frame.convertTo(frame, CV_8U, 0.6, 40.0);  // darker, lower contrast
  const WarpState s = tracker.align(frame, tracker.warp().fromCorners(q0)).state;
  EXPECT_LT(cornerError(tracker.warp().imageCorners(s), truth), 0.5);
}

TEST(Cascade, TrackLoopFollowsSlowMotionAndFlagsAForeignImage) {
  const Corners q0 = exampleQuad();
  HyperplaneTracker tracker(quietConfig());
  tracker.initialize(texturedFrame(q0), q0);
  Corners truth = q0;
  for (int k = 1; k <= 10; ++k) {
    Eigen::Matrix<double, 8, 1> d;
    d << 3, 1, 3, 1.5, 3, 1, 3, 0.5;
    truth = offsetQuad(truth, d);
    const TrackStep step = tracker.track(texturedFrame(truth));
    ASSERT_TRUE(step.ok()) << "frame " << k << ": " << step.reason;
    EXPECT_LT(cornerError(step.corners, truth), 0.5) << "frame " << k;
    EXPECT_GT(step.correlation, 0.9);
  }
  // A uniform-noise frame: nothing resembles the template.
  cv::Mat noise(480, 640, CV_8UC1);
  Rng rng(3);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols; ++x) noise.at<unsigned char>(y, x) = static_cast<unsigned char>(rng.uniformInt(0, 255));
  const TrackStep lost = tracker.track(noise);
  EXPECT_FALSE(lost.ok());
  EXPECT_FALSE(lost.reason.empty());
  // The estimate is kept, and tracking resumes when the target is back:
  // found on its first frame, ok from the next, which confirms it.
  EXPECT_LT(cornerError(lost.corners, truth), 0.5);
  const TrackStep found = tracker.track(texturedFrame(truth));
  EXPECT_EQ(found.loss, LossReason::Unconfirmed) << found.reason;
  EXPECT_LT(cornerError(found.corners, truth), 0.5);
  const TrackStep back = tracker.track(texturedFrame(truth));
  EXPECT_TRUE(back.ok()) << back.reason;
  EXPECT_LT(cornerError(back.corners, truth), 0.5);
}

}  // namespace
}  // namespace invjac

namespace invjac {
namespace {

TEST(Cascade, LearningDoesNotDependOnTheThreadCount) {
  const Corners q0 = exampleQuad();
  const cv::Mat f = texturedFrame(q0);
  TrackerLearnOptions c;
  c.points = 100;
  c.samples_per_level = 300;
  c.threads = 1;
  const TrackerModel a = learnTrackerModel(f, q0, c);
  c.threads = 2;
  const TrackerModel b = learnTrackerModel(f, q0, c);
  ASSERT_EQ(a.levels.size(), b.levels.size());
  for (std::size_t l = 0; l < a.levels.size(); ++l) EXPECT_EQ((a.levels[l].J - b.levels[l].J).norm(), 0.0f);
  c.seed = 2;
  const TrackerModel other = learnTrackerModel(f, q0, c);
  EXPECT_GT((other.levels[0].J - a.levels[0].J).norm(), 0.0f);  // the seed matters
}

}  // namespace
}  // namespace invjac
