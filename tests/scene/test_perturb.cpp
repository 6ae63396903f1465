// Photometric and geometric perturbations.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "invjac/core/angles.hpp"
#include "invjac/scene/perturb.hpp"
#include "invjac/scene/view.hpp"

namespace invjac {
namespace {

cv::Mat texturedView() {
  return ViewRenderer(PinholeCamera(), PlanarTarget::builtin()).renderFloat(Pose::fromThetaU({0, 0, 1.5}, {0, 0, 0}));
}

TEST(Perturb, GainAndBias) {
  cv::Mat img = texturedView();
  const cv::Mat before = img.clone();
  applyGainBias(img, 0.7, -12.5);
  cv::Mat expected = before * 0.7 - 12.5;
  EXPECT_LT(cv::norm(img, expected, cv::NORM_INF), 1e-4);
  cv::Mat u8(4, 4, CV_8U);
  EXPECT_THROW(applyGainBias(u8, 1, 0), std::invalid_argument);
}

TEST(Perturb, NoiseHasTheRequestedSigmaAndIsSeeded) {
  cv::Mat a(200, 300, CV_32F, cv::Scalar(100)), b = a.clone(), c = a.clone();
  Rng r1(42), r2(42), r3(43);
  addGaussianNoise(a, 3.0, r1);
  addGaussianNoise(b, 3.0, r2);
  addGaussianNoise(c, 3.0, r3);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 1.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  EXPECT_NEAR(mean[0], 100.0, 0.05);
  EXPECT_NEAR(sd[0], 3.0, 0.05);
  EXPECT_THROW(addGaussianNoise(a, -1, r1), std::invalid_argument);
}

TEST(Perturb, GaussianBlurMatchesOpenCV) {
  const cv::Mat img = texturedView();
  for (double sigma : {0.8, 2.0, 3.5}) {
    const cv::Mat mine = gaussianBlur(img, sigma);
    cv::Mat ref;
    const int k = 2 * static_cast<int>(std::ceil(3 * sigma)) + 1;
    cv::GaussianBlur(img, ref, cv::Size(k, k), sigma, sigma, cv::BORDER_REPLICATE);
    EXPECT_LT(cv::norm(mine, ref, cv::NORM_L1) / static_cast<double>(img.total()), 0.05) << sigma;
    cv::Scalar m0 = cv::mean(img), m1 = cv::mean(mine);
    EXPECT_NEAR(m0[0], m1[0], 0.2);
  }
  EXPECT_EQ(cv::norm(gaussianBlur(img, 0), img, cv::NORM_INF), 0.0);
}

TEST(Perturb, MotionBlurSmearsAlongItsDirectionOnly) {
  // A vertical step edge: horizontal blur turns it into a ramp about as wide
  // as the blur; vertical blur leaves it untouched.
  cv::Mat edge(60, 100, CV_32F, cv::Scalar(0));
  edge(cv::Rect(50, 0, 50, 60)).setTo(200);
  const cv::Mat h = motionBlur(edge, 10.0, 0.0);
  const cv::Mat v = motionBlur(edge, 10.0, kPi / 2);
  EXPECT_LT(cv::norm(v, edge, cv::NORM_INF), 1e-3);
  int ramp = 0;
  for (int x = 0; x < 100; ++x) {
    const float val = h.at<float>(30, x);
    if (val > 1 && val < 199) ++ramp;
  }
  EXPECT_GE(ramp, 8);
  EXPECT_LE(ramp, 12);
  EXPECT_NEAR(h.at<float>(30, 50) + h.at<float>(30, 49), 200.0f, 25.0f);  // symmetric about the edge
  // Constant images stay constant; short blurs are the identity.
  cv::Mat flat(20, 20, CV_32F, cv::Scalar(77));
  EXPECT_LT(cv::norm(motionBlur(flat, 7.3, 0.4), flat, cv::NORM_INF), 1e-3);
  EXPECT_EQ(cv::norm(motionBlur(edge, 0.5, 0.0), edge, cv::NORM_INF), 0.0);
}

TEST(Perturb, OccluderCoversItsRectangleOnly) {
  cv::Mat img(200, 200, CV_32F, cv::Scalar(128));
  Occluder o;
  o.cx = 100;
  o.cy = 80;
  o.half_width = 30;
  o.half_height = 20;
  o.angle_rad = 0;
  o.gray = 50;
  o.stripe_contrast = 0;
  drawOccluder(img, o);
  EXPECT_FLOAT_EQ(img.at<float>(80, 100), 50.0f);
  EXPECT_FLOAT_EQ(img.at<float>(99, 129), 50.0f);  // inside, near the corner
  EXPECT_FLOAT_EQ(img.at<float>(80, 132), 128.0f);
  EXPECT_FLOAT_EQ(img.at<float>(102, 100), 128.0f);
  // Rotated by 90 degrees, the long side is vertical.
  cv::Mat rot(200, 200, CV_32F, cv::Scalar(128));
  o.angle_rad = kPi / 2;
  drawOccluder(rot, o);
  EXPECT_FLOAT_EQ(rot.at<float>(80 + 27, 100), 50.0f);
  EXPECT_FLOAT_EQ(rot.at<float>(80, 100 + 27), 128.0f);
  o.half_width = 0;
  EXPECT_THROW(drawOccluder(rot, o), std::invalid_argument);
}

}  // namespace
}  // namespace invjac
