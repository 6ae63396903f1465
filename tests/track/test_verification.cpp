// The verification that does not trust the predictor: a frame is `ok` only
// when the quadrilateral can follow from the last good one by a real motion
// and the samples no predictor saw agree with the template. Each test is a
// silent-failure mode seen on real footage (docs/tracker.md, "Verification").
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "invjac/core/angles.hpp"
#include "invjac/scene/target.hpp"
#include "invjac/track/features.hpp"
#include "invjac/track/plausibility.hpp"
#include "invjac/track/tracker.hpp"
#include "synthetic.hpp"
#include "track/sampling.hpp"

namespace invjac {
namespace {

Corners rectangleAt(double x, double y, double w, double h) {
  return {Eigen::Vector2d(x, y), Eigen::Vector2d(x + w, y), Eigen::Vector2d(x + w, y + h), Eigen::Vector2d(x, y + h)};
}

Corners similarity(const Corners& q, double angle, double scale, const Eigen::Vector2d& shift) {
  const Eigen::Vector2d c = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  const Eigen::Matrix2d R = scale * Eigen::Rotation2Dd(angle).toRotationMatrix();
  Corners out;
  for (std::size_t i = 0; i < 4; ++i) out[i] = c + shift + R * (q[i] - c);
  return out;
}

TEST(Plausibility, FastSimilaritiesPassShapeAndSizeJumpsDoNot) {
  const MotionBounds b;
  const Corners prev = rectangleAt(220, 140, 200, 120);
  // A fast real motion: 40 px, 10 degrees, 10 % closer, a little perspective.
  Corners fast = similarity(prev, 10 * kDegree, 1.1, Eigen::Vector2d(40, -30));
  fast[2] += Eigen::Vector2d(6, 4);
  EXPECT_EQ(implausibleMotion(b, prev, fast), "");
  EXPECT_LT(quadMotion(prev, fast).distortion, 0.05);

  // The flip: the same rectangle with its corners relabelled (a rotated
  // quadrilateral over the target).
  const Corners flipped = {prev[1], prev[2], prev[3], prev[0]};
  EXPECT_NE(implausibleMotion(b, prev, flipped), "");
  // A square relabelled is an exact 90 degree rotation: refused for the
  // angle.
  const Corners square = rectangleAt(220, 140, 150, 150);
  const std::string turned = implausibleMotion(b, square, {square[1], square[2], square[3], square[0]});
  EXPECT_NE(turned.find("turned by 90"), std::string::npos) << turned;

  // The sliver recovery once accepted: one corner at x = 160000.
  Corners sliver = prev;
  sliver[2].x() = 160000;
  const std::string s = implausibleMotion(b, prev, sliver);
  EXPECT_NE(s.find("changed shape"), std::string::npos) << s;

  // The lock onto a part of the texture: the warp shrunk to half.
  const Corners shrunk = similarity(prev, 0, 0.5, Eigen::Vector2d(-50, -30));
  EXPECT_NE(implausibleMotion(b, prev, shrunk).find("changed size by a factor 2"), std::string::npos);
  // After frames without a good estimate the target may have moved more.
  const Corners closer = similarity(prev, 0, 1.6, Eigen::Vector2d(0, 0));
  EXPECT_NE(implausibleMotion(b, prev, closer, 1), "");
  EXPECT_EQ(implausibleMotion(b, prev, closer, 3), "");
  // Non-finite corners are never plausible.
  Corners nan = prev;
  nan[0].x() = std::nan("");
  EXPECT_NE(implausibleMotion(b, prev, nan, 100), "");
}

// The template of mire-2 is a black face with a few white discs. A warp
// 15 px off still correlates at 0.996 once the robust correlation has
// dropped the disagreeing samples, because those are the discs: the share
// of the salient samples that agree tells it.
TEST(Plausibility, SalientAgreementSeesWhatTheRobustCorrelationDrops) {
  const int n = 400;
  Eigen::VectorXf ref(n), shifted(n);
  // Sensor noise on the black face, independent in the two.
  for (int k = 0; k < n; ++k) {
    ref(k) = 20.0f + 3.0f * static_cast<float>(std::sin(1.7 * k));
    shifted(k) = 20.0f + 3.0f * static_cast<float>(std::cos(2.3 * k));
  }
  // The big disc (15 % of the samples) and small ones (10 %).
  for (int k = 100; k < 160; ++k) ref(k) = 230;
  for (int k = 0; k < 40; ++k) ref(200 + 40 * (k / 8) + k % 8) = 230;
  // The wrong warp keeps the big disc, a fifth of the small ones, and puts
  // a few samples of the black face on a disc instead.
  shifted.segment(100, 60) = ref.segment(100, 60);
  shifted.segment(200, 8) = ref.segment(200, 8);
  for (int k = 0; k < 10; ++k) shifted(20 + k) = 230;
  double inliers = 0;
  const double ncc = robustCorrelation(shifted, ref, &inliers);
  EXPECT_GT(inliers, 0.85);  // the robust correlation keeps nearly every sample...
  EXPECT_GT(ncc, 0.9);      // ...and finds the match good
  // 68 of the 100 salient samples agree: under the tracker's 0.75.
  EXPECT_NEAR(salientAgreement(shifted, ref), 0.68, 0.01);
  EXPECT_LT(salientAgreement(shifted, ref), TrackOptions{}.min_salient_agreement);
  EXPECT_DOUBLE_EQ(salientAgreement(ref, ref), 1.0);
}

TrackerLearnOptions quick() {
  TrackerLearnOptions c;
  c.threads = 2;
  c.points = 144;
  return c;
}

// The lock onto a self-similar part: rows of the same pattern, two frames
// blurred with an occluder over the target and a copy of the texture at
// half size beside it. Whatever the cascade locks onto, no frame is `ok`
// more than 5 px from the truth, and the tracker is back on the target at
// the next sharp frame. (We did not reproduce the real-footage lock here:
// with the verification off these two frames are reported lost too, by the
// correlation floor; the verification's own rules are tested above.)
TEST(Verification, NoSilentLockOntoASelfSimilarPart) {
  // Two rows of two copies of one pattern (the project texture's top-left
  // corner), each a little brighter than the one before: 120 px apart,
  // beyond the coarsest level's reach (25 % of 240 px), or the period
  // itself would be ambiguous.
  const cv::Mat tile = builtinTexture(256)(cv::Rect(0, 0, 120, 120));
  cv::Mat texture(240, 240, CV_8UC1);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) tile.convertTo(texture(cv::Rect(120 * c, 120 * r, 120, 120)), CV_8U, 1.0, 6.0 * (2 * r + c));
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.0);
  auto paste = [&texture](cv::Mat& frame, const Corners& q) { pasteImage(texture, q, frame); };
  const Corners q0 = rectangleAt(200, 120, 240, 240);
  auto truth = [&](int k) { return similarity(q0, 0.01 * k, 1.0, Eigen::Vector2d(3.0 * k, 1.0 * k)); };
  auto frame = [&](int k, bool hard) {
    cv::Mat f(480, 640, CV_8UC1, cv::Scalar(100));
    if (hard) {
      // The half-size copy where the target's top-left part was.
      paste(f, similarity(truth(k), 0, 0.5, Eigen::Vector2d(-60, -60)));
    }
    paste(f, truth(k));
    if (hard) {
      cv::GaussianBlur(f, f, cv::Size(0, 0), 4.0);
      cv::rectangle(f, cv::Rect(static_cast<int>(truth(k)[0].x()) + 60, 0, 90, 480), cv::Scalar(160), cv::FILLED);
    }
    return f;
  };
  HyperplaneTracker t(quick());
  t.initialize(frame(0, false), truth(0));
  int ok_frames = 0;
  bool lost = false;
  for (int k = 1; k <= 8; ++k) {
    const bool hard = k == 4 || k == 5;
    const TrackStep step = t.track(frame(k, hard));
    const double e = cornerError(step.corners, truth(k));
    if (step.ok()) {
      ++ok_frames;
      EXPECT_LT(e, 5.0) << "frame " << k << " reported ok " << e << " px from the truth";
    }
    if (!hard) {
      // Found again after lost frames: right, and ok once confirmed.
      if (lost && !step.ok()) {
        EXPECT_EQ(step.loss, LossReason::Unconfirmed) << "frame " << k << ": " << step.reason;
      } else {
        EXPECT_TRUE(step.ok()) << "frame " << k << ": " << step.reason;
      }
      EXPECT_LT(e, 0.5) << "frame " << k;
    }
    lost = !step.ok() && step.loss != LossReason::Unconfirmed;
  }
  EXPECT_GE(ok_frames, 5);
}

// A template whose texture does not fix its corners (one disc: turning it
// about its centre changes nothing) is refused before any learning, with
// the field to lower; at 0 the check is off (here the learner's own rank
// test then refuses the disc: a real one, mire-2's, passes it).
TEST(Verification, ATemplateThatCannotFixItsCornersIsRefused) {
  HyperplaneTracker refusing(quick());
  try {
    refusing.initialize(testing::discFrame(), exampleQuad());
    FAIL() << "a lone disc was accepted as a template";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does not fix its corners"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("TrackOptions::min_template_constraint"), std::string::npos) << e.what();
  }
  TrackOptions o;
  o.min_template_constraint = 0;
  HyperplaneTracker unchecked(quick(), o);
  try {
    unchecked.initialize(testing::discFrame(), exampleQuad());
  } catch (const std::exception& e) {
    EXPECT_EQ(std::string(e.what()).find("does not fix its corners"), std::string::npos) << e.what();
  }
  EXPECT_LT(unchecked.templateConstraint(), 0.01);
  HyperplaneTracker textured(quick());
  textured.initialize(texturedFrame(exampleQuad()), exampleQuad());
  EXPECT_GT(textured.templateConstraint(), 0.05);
}

}  // namespace
}  // namespace invjac
