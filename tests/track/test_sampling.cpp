// Gray levels and their gradients at template points seen through a
// homography: on a ramp, where bilinear interpolation and central
// differences are exact, they must equal the ramp and its derivative.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "track/sampling.hpp"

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

}  // namespace
}  // namespace invjac
