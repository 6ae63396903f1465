// Gray levels and their gradients at template points seen through a
// homography: on a ramp, where bilinear interpolation and central
// differences are exact, they must equal the ramp and its derivative.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <opencv2/core.hpp>
#include <algorithm>
#include <random>

#include "track/sampling.hpp"
#include "../common/kernel_paths.hpp"

namespace invjac {
namespace {

TEST(SampleWarpedGradient, IsTheRampAndItsDerivativeThroughTheHomography) {
  for (const int depth : {CV_8U, CV_32F}) {
    // 8 bits hold the ramp x + y exactly over the frame.
    const double a = depth == CV_8U ? 1 : 0.31, b = depth == CV_8U ? 1 : -0.17, c = depth == CV_8U ? 0 : 90;
    cv::Mat ramp(96, 160, CV_32F);
    for (int y = 0; y < ramp.rows; ++y)
      for (int x = 0; x < ramp.cols; ++x) ramp.at<float>(y, x) = static_cast<float>(a * x + b * y + c);
    cv::Mat image;
    ramp.convertTo(image, depth);
    Eigen::Matrix3d H;
    H << 0.9, 0.1, 20.5, -0.05, 1.1, 10.25, 1e-4, -2e-4, 1;
    std::vector<Eigen::Vector2d> points;
    for (int k = 0; k < 34; ++k) points.emplace_back(3.3 * k, 2.1 * k + 1.7);
    points.emplace_back(-30, 5);  // maps left of the image: outside
    Eigen::VectorXf value, dx, dy, plain;
    std::vector<char> inside;
    sampleWarpedGradient(image, H, points, value, dx, dy, inside);
    sampleWarped(image, H, points, plain);
    int checked = 0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const Eigen::Vector3d p = H * Eigen::Vector3d(points[k].x(), points[k].y(), 1);
      const double x = p.x() / p.z(), y = p.y() / p.z();
      const bool expected_inside = x >= 1 && y >= 1 && x <= image.cols - 2 && y <= image.rows - 2;
      ASSERT_EQ(static_cast<bool>(inside[k]), expected_inside) << "point " << k;
      if (!expected_inside) continue;
      ++checked;
      const Eigen::Index i = static_cast<Eigen::Index>(k);
      EXPECT_NEAR(value(i), a * x + b * y + c, 2e-3) << "point " << k;
      EXPECT_NEAR(value(i), plain(i), 1e-4);
      // d(x, y)/dr of the projective map.
      const double w = p.z();
      const double dxdu = (H(0, 0) - x * H(2, 0)) / w, dxdv = (H(0, 1) - x * H(2, 1)) / w;
      const double dydu = (H(1, 0) - y * H(2, 0)) / w, dydv = (H(1, 1) - y * H(2, 1)) / w;
      EXPECT_NEAR(dx(i), a * dxdu + b * dydu, 1e-4) << "point " << k;
      EXPECT_NEAR(dy(i), a * dxdv + b * dydv, 1e-4) << "point " << k;
    }
    EXPECT_GT(checked, 25);
    EXPECT_FALSE(inside.back());
  }
}

// The last row and column are one pixel from the border: outside, and
// nothing beyond the image is read (the sanitizers watch that).
TEST(SampleWarpedGradient, PointsOnTheMarginAreOutside) {
  cv::Mat image(8, 8, CV_8U, cv::Scalar(50));
  const std::vector<Eigen::Vector2d> points = {{6, 6}, {6.5, 3}, {1, 1}, {0.5, 3}};
  Eigen::VectorXf value, dx, dy;
  std::vector<char> inside;
  const double share = sampleWarpedGradient(image, Eigen::Matrix3d::Identity(), points, value, dx, dy, inside);
  EXPECT_EQ(inside, (std::vector<char>{1, 0, 1, 0}));
  EXPECT_DOUBLE_EQ(share, 0.5);
  EXPECT_FLOAT_EQ(value(0), 50.0f);
  EXPECT_FLOAT_EQ(dx(0), 0.0f);
}

// 8-bit images are sampled four points at a time; that path must give the
// one-point path's values to the bit, on a region of a larger image (a row
// step longer than the row), with points on, near and past the border.
void expectManyAtATimeEqualsOneByOne() {
  cv::Mat big(70, 90, CV_8U);
  cv::randu(big, 0, 256);
  const cv::Mat image = big(cv::Rect(7, 5, 61, 47));
  Eigen::Matrix3d H;
  H << 0.8, 0.15, 3.25, -0.1, 0.9, 2.5, 2e-3, -1e-3, 1;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-6, 72);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 203; ++k) points.emplace_back(u(rng), u(rng));
  // Just inside the last pixel centre, one pixel in from it, and just
  // inside the first.
  const Eigen::Matrix3d H_inv = H.inverse();
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(59.999, 45.999), Eigen::Vector2d(58.999, 44.999), Eigen::Vector2d(1e-3, 1e-3)}) {
    const Eigen::Vector3d r = H_inv * Eigen::Vector3d(q.x(), q.y(), 1);
    points.emplace_back(r.head<2>() / r.z());
  }
  // Whole groups of eight inside the image: beside its left column, in the
  // middle (where the eight-point kernel gathers pixels as 32-bit words)
  // and beside its right column (where it loads pixel pairs one by one).
  while (points.size() % 8) points.emplace_back(u(rng), u(rng));
  for (const double x : {0.25, 30.5, 59.75})
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d r = H_inv * Eigen::Vector3d(x + 0.02 * k, 10 + 3.5 * k, 1);
      points.emplace_back(r.head<2>() / r.z());
    }
  Eigen::VectorXf all, one, value, dx, dy, one_value, one_dx, one_dy;
  std::vector<char> in_all, in_one, in_grad, in_grad_one;
  sampleWarped(image, H, points, all, &in_all);
  sampleWarpedGradient(image, H, points, value, dx, dy, in_grad);
  int inside = 0, inside_grad = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Index i = static_cast<Eigen::Index>(k);
    sampleWarped(image, H, {points[k]}, one, &in_one);
    ASSERT_EQ(in_all[k], in_one[0]) << "point " << k;
    if (in_one[0]) {
      EXPECT_EQ(all(i), one(0)) << "point " << k;
    }
    inside += in_one[0];
    sampleWarpedGradient(image, H, {points[k]}, one_value, one_dx, one_dy, in_grad_one);
    ASSERT_EQ(in_grad[k], in_grad_one[0]) << "point " << k;
    if (!in_grad_one[0]) continue;
    ++inside_grad;
    EXPECT_EQ(value(i), one_value(0)) << "point " << k;
    EXPECT_EQ(dx(i), one_dx(0)) << "point " << k;
    EXPECT_EQ(dy(i), one_dy(0)) << "point " << k;
  }
  // Most groups of four are whole inside, and some are not.
  EXPECT_GT(inside, 100);
  EXPECT_LT(inside, static_cast<int>(points.size()) - 10);
  EXPECT_GT(inside_grad, 90);
  const std::size_t n = 206;  // the three points by the corners
  EXPECT_TRUE(in_all[n - 3] && in_all[n - 2] && in_all[n - 1]);
  EXPECT_TRUE(!in_grad[n - 3] && in_grad[n - 2] && !in_grad[n - 1]);
  EXPECT_TRUE(std::all_of(in_all.end() - 24, in_all.end(), [](char c) { return c; }));
}

TEST(SampleWarped, ManyAtATimeEqualsOneByOne) { onEveryKernelPath(expectManyAtATimeEqualsOneByOne); }

}  // namespace
}  // namespace invjac
