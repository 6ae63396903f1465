// Roll symmetry of the goal view: found on a grid of dots (90°) and on a
// texture made of a half and its half-turn (180° only), not on the builtin
// texture or a photograph.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "invjac/core/random.hpp"
#include "invjac/servo/symmetry.hpp"

namespace invjac {
namespace {

const PinholeCamera kCamera(250, 250, 159.5, 119.5, 320, 240);
const Pose kGoal = Pose::fromThetaU({0, 0, 2.0}, {0, 0, 0});

cv::Mat noiseTexture(int w, int h, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat t(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) t.at<unsigned char>(y, x) = static_cast<unsigned char>(rng.uniform() * 255);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 6.0);
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  return t;
}

TEST(RollSymmetry, FindsTheRollsOfADotGrid) {
  cv::Mat t(240, 240, CV_8UC1, cv::Scalar(240));
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) cv::circle(t, {30 + 60 * j, 30 + 60 * i}, 14, cv::Scalar(20), cv::FILLED, cv::LINE_AA);
  const RollSymmetry s = detectRollSymmetry(kCamera, PlanarTarget(t, 1.0, 1.0), kGoal);
  ASSERT_EQ(s.rolls_deg.size(), 3u);
  EXPECT_DOUBLE_EQ(s.rolls_deg[0], 90);
  EXPECT_DOUBLE_EQ(s.rolls_deg[1], 180);
  EXPECT_DOUBLE_EQ(s.rolls_deg[2], 270);
  for (double r : s.residual_ratio) EXPECT_LT(r, 0.2);
}

TEST(RollSymmetry, FindsAHalfTurnOnly) {
  // Top half random, bottom half the top one turned by 180°.
  cv::Mat t = noiseTexture(256, 256, 5), top = t(cv::Rect(0, 0, 256, 128)), bottom;
  cv::rotate(top, bottom, cv::ROTATE_180);
  bottom.copyTo(t(cv::Rect(0, 128, 256, 128)));
  const RollSymmetry s = detectRollSymmetry(kCamera, PlanarTarget(t, 1.0, 1.0), kGoal);
  ASSERT_EQ(s.rolls_deg.size(), 1u);
  EXPECT_DOUBLE_EQ(s.rolls_deg[0], 180);
}

TEST(RollSymmetry, NoneOnTexturesWithoutSymmetry) {
  EXPECT_FALSE(detectRollSymmetry(kCamera, PlanarTarget::builtin(), kGoal).symmetric());
  EXPECT_FALSE(detectRollSymmetry(kCamera, PlanarTarget(noiseTexture(256, 256, 9), 1.0, 1.0), kGoal).symmetric());
  const PlanarTarget klimt =
      PlanarTarget::fromImageFile(std::string(INVJAC_SOURCE_DIR) + "/datasets/servo-heldout/klimt.jpg", 0.6, 0.43);
  EXPECT_FALSE(detectRollSymmetry(PinholeCamera(435, 435, 79.75, 59.75, 160, 120), klimt,
                                  Pose::fromThetaU({0, 0, 1.0}, {0, 0, 0}))
                   .symmetric());
}

}  // namespace
}  // namespace invjac
