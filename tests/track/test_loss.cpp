// The loss test every tracking method shares: each reason fires on the
// evidence it names, in order, with a message for people.
#include <gtest/gtest.h>

#include <limits>

#include "invjac/track/frame_tracker.hpp"

namespace invjac {
namespace {

TemplateMatch goodMatch() { return {0.95, 1.0, 0.9}; }

TEST(Loss, EachReasonFiresOnItsEvidence) {
  const LossOptions o;
  const Corners square = rectangleQuad(100, 100);
  std::string message = "stale";
  EXPECT_EQ(lossTest(o, square, goodMatch(), &message), LossReason::None);
  EXPECT_EQ(message, "");

  Corners nan = square;
  nan[2].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(lossTest(o, nan, goodMatch(), &message), LossReason::NonFiniteWarp);
  EXPECT_EQ(message, "non-finite warp");

  Corners twisted = square;
  std::swap(twisted[1], twisted[2]);
  EXPECT_EQ(lossTest(o, twisted, goodMatch(), &message), LossReason::DegenerateWarp);
  EXPECT_NE(message.find("degenerate warp: "), std::string::npos) << message;
  EXPECT_EQ(lossTest(o, rectangleQuad(4, 4), goodMatch()), LossReason::DegenerateWarp);  // 16 px^2 < 25

  TemplateMatch m = goodMatch();
  m.inside = 0.5;
  EXPECT_EQ(lossTest(o, square, m, &message), LossReason::OutOfView);
  EXPECT_EQ(message, "target out of view");
  m = goodMatch();
  m.inliers = 0.5;
  EXPECT_EQ(lossTest(o, square, m), LossReason::FewInliers);
  m = goodMatch();
  m.ncc = 0.5;
  EXPECT_EQ(lossTest(o, square, m), LossReason::LowCorrelation);
  // The geometry is judged before the match.
  EXPECT_EQ(lossTest(o, twisted, m), LossReason::DegenerateWarp);
}

}  // namespace
}  // namespace invjac
