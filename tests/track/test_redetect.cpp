// Coming back after a loss (docs/tracker.md, "Coming back after a loss"):
// the coarse global search finds the template wherever it reappears, and
// the tracker, lost while it is gone, comes back on its own through the
// verified cascade started there, never reporting a wrong place as ok.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "invjac/track/redetect.hpp"
#include "invjac/track/tracker.hpp"
#include "synthetic.hpp"
#include "../common/errors.hpp"

namespace invjac {
namespace {

Corners movedQuad(const Corners& q, double dx, double dy, double angle = 0, double scale = 1) {
  const Eigen::Vector2d c = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  const Eigen::Matrix2d R = scale * Eigen::Rotation2Dd(angle).toRotationMatrix();
  Corners out;
  for (std::size_t i = 0; i < 4; ++i) out[i] = c + Eigen::Vector2d(dx, dy) + R * (q[i] - c);
  return out;
}

// A 90 px template (the size mire-jumps' is to its 320 x 240 frames).
Corners jumpQuad() {
  return {Eigen::Vector2d(250, 180), Eigen::Vector2d(340, 180), Eigen::Vector2d(340, 270), Eigen::Vector2d(250, 270)};
}

TEST(Redetection, CoarseSearchFindsTheTemplateAnywhere) {
  const Corners q = jumpQuad();
  const Redetector r(texturedFrame(q), q);
  for (const Eigen::Vector2d& shift : {Eigen::Vector2d(-200, -130), Eigen::Vector2d(230, 150), Eigen::Vector2d(-240, 160)}) {
    const Corners truth = movedQuad(q, shift.x(), shift.y(), 0.1, 1.1);
    const std::vector<Redetector::Place> places = r.search(texturedFrame(truth));
    ASSERT_FALSE(places.empty());
    // The best place is within the cascade's reach (25 % of the side) of the truth.
    EXPECT_LT(cornerError(places.front().corners, truth), 0.25 * 90) << shift.transpose();
    EXPECT_GT(places.front().score, 0.5);
  }
  // A frame without the target gives nothing worth trying, or only weak places.
  const cv::Mat flat(480, 640, CV_8UC1, cv::Scalar(128));
  EXPECT_TRUE(r.search(flat).empty());
  EXPECT_NE(testing::errorOf<std::invalid_argument>([&] { Redetector bad(cv::Mat(), q); }).find("gray"),
            std::string::npos);
}

struct JumpRun {
  int silent = 0, ok_while_gone = 0, found_after = -1, back_after = -1;
  double error_found = 0, error_back = 0;
};

// The target shows, vanishes for `gone` frames, and reappears far away
// (beyond any shift of the last good estimate), slightly turned.
JumpRun runJump(const TrackerModel& model, const TrackOptions& o, const Eigen::Vector2d& jump, int gone) {
  const Corners q = jumpQuad();
  HyperplaneTracker t(model, o);
  const cv::Mat f0 = texturedFrame(q);
  t.initialize(f0, q);
  JumpRun r;
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(90));
  for (int k = 0; k < gone; ++k) {
    const TrackStep s = t.track(blank);
    r.ok_while_gone += s.ok();
  }
  const Corners back = movedQuad(q, jump.x(), jump.y(), 0.08, 0.95);
  for (int k = 0; k < 5; ++k) {
    const Corners truth = movedQuad(back, 2.0 * k, -1.0 * k);
    const TrackStep s = t.track(texturedFrame(truth));
    const double e = cornerError(s.corners, truth);
    r.silent += s.ok() && e > 5.0;
    if ((s.ok() || s.loss == LossReason::Unconfirmed) && r.found_after < 0) {
      r.found_after = k;
      r.error_found = e;
    }
    if (s.ok() && r.back_after < 0) {
      r.back_after = k;
      r.error_back = e;
    }
  }
  return r;
}

TEST(Redetection, TrackerComesBackAfterAJumpAcrossTheFrame) {
  const Corners q = jumpQuad();
  TrackerLearnOptions learn;
  learn.threads = 2;
  const TrackerModel model = learnTrackerModel(texturedFrame(q), q, learn);
  for (const Eigen::Vector2d& jump : {Eigen::Vector2d(-190, -120), Eigen::Vector2d(220, 140)}) {
    const JumpRun with = runJump(model, TrackOptions{}, jump, 3);
    EXPECT_EQ(with.ok_while_gone, 0);
    EXPECT_EQ(with.silent, 0);
    // Found on the first frame after the jump, reported ok from the next
    // one, which confirms it.
    EXPECT_EQ(with.found_after, 0) << "not found on the first frame after the jump " << jump.transpose();
    EXPECT_LT(with.error_found, 0.5);
    EXPECT_EQ(with.back_after, 1) << jump.transpose();
    EXPECT_LT(with.error_back, 0.5);
    // Without the global search the shifts around the last good estimate
    // do not reach that far: the re-detection is what brings it back.
    TrackOptions off;
    off.redetect = false;
    const JumpRun without = runJump(model, off, jump, 3);
    EXPECT_EQ(without.silent, 0);
    EXPECT_EQ(without.found_after, -1);
    EXPECT_EQ(without.back_after, -1);
  }
}

// Another textured object where the target was: the global search proposes
// places on it, and the verification refuses them all.
TEST(Redetection, NeverAcceptsAPlaceThatOnlyLooksAlike) {
  const Corners q = jumpQuad();
  TrackerLearnOptions learn;
  learn.threads = 2;
  HyperplaneTracker t(learn);
  t.initialize(texturedFrame(q), q);
  // The same texture flipped upside down, elsewhere: similar statistics,
  // not the template.
  cv::Mat other = texturedFrame(movedQuad(q, -150, 60));
  cv::Mat flipped;
  cv::flip(other, flipped, 0);
  int ok = 0;
  for (int k = 0; k < 4; ++k) ok += t.track(flipped).ok();
  EXPECT_EQ(ok, 0);
}

// Two copies of the target after a loss: both pass the verification, so
// the frame is ambiguous and reported lost rather than one of them guessed;
// once one copy is gone the tracker takes the other.
TEST(Redetection, TwoCopiesAreAmbiguousNotGuessed) {
  const Corners q = jumpQuad();
  TrackerLearnOptions learn;
  learn.threads = 2;
  HyperplaneTracker t(learn);
  t.initialize(texturedFrame(q), q);
  const Corners a = movedQuad(q, -180, -110), b = movedQuad(q, 200, 120);
  cv::Mat both = texturedFrame(a);
  const cv::Mat second = texturedFrame(b);
  cv::Mat mask(both.size(), CV_8U, cv::Scalar(0));
  std::vector<cv::Point> poly;
  for (const Eigen::Vector2d& c : b) poly.emplace_back(static_cast<int>(c.x()), static_cast<int>(c.y()));
  cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  second.copyTo(both, mask);
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(90));
  EXPECT_FALSE(t.track(blank).ok());
  const TrackStep s = t.track(both);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.loss, LossReason::AmbiguousMatch) << s.reason;
  EXPECT_NE(s.reason.find("px apart"), std::string::npos) << s.reason;
  const TrackStep found = t.track(second);
  EXPECT_EQ(found.loss, LossReason::Unconfirmed) << found.reason;
  EXPECT_LT(cornerError(found.corners, b), 0.5);
  const TrackStep back = t.track(second);
  EXPECT_TRUE(back.ok()) << back.reason;
  EXPECT_LT(cornerError(back.corners, b), 0.5);
}

}  // namespace
}  // namespace invjac
