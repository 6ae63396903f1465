// The lens models against the tools that define them: OpenCV's projection
// (cv::projectPoints) and undistortion (cv::undistortPoints), ViSP's
// conversions; whole frames undistorted.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "../common/errors.hpp"
#include "invjac/geometry/lens.hpp"

namespace invjac {
namespace {

using testing::contains;
using testing::errorOf;

const PinholeCamera kCamera(536.06, 536.01, 342.37, 235.53, 640, 480);

// OpenCV's projection of ideal pixels (through normalised points at Z = 1).
Eigen::Vector2d opencvDistort(const std::vector<double>& d, const Eigen::Vector2d& ideal) {
  const Eigen::Vector2d xn = kCamera.pixelToNormalized(ideal);
  std::vector<cv::Point3d> X = {{xn.x(), xn.y(), 1.0}};
  std::vector<cv::Point2d> x;
  const cv::Matx33d K(kCamera.fx, 0, kCamera.cx, 0, kCamera.fy, kCamera.cy, 0, 0, 1);
  cv::projectPoints(X, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, d, x);
  return {x[0].x, x[0].y};
}

std::vector<Eigen::Vector2d> imageGrid() {
  std::vector<Eigen::Vector2d> points;
  for (double y = 0; y <= 479; y += 59.875)
    for (double x = 0; x <= 639; x += 79.875) points.emplace_back(x, y);
  return points;
}

TEST(Lens, BrownModelIsOpenCVsForEveryCoefficientCount) {
  // calibrateCamera's fit of OpenCV's left*.jpg chessboards, then the
  // rational and thin-prism terms on top.
  const std::vector<double> five = {-0.2651, -0.0466, 0.00183, -0.000315, 0.2521};
  for (const std::vector<double>& d :
       {std::vector<double>(five.begin(), five.begin() + 4), five,
        std::vector<double>{-0.2651, -0.0466, 0.00183, -0.000315, 0.2521, 0.01, -0.02, 0.03},
        std::vector<double>{-0.2651, -0.0466, 0.00183, -0.000315, 0.2521, 0.01, -0.02, 0.03, 0.001, -0.002, 0.0015,
                            0.0005}}) {
    const CalibratedCamera cam(kCamera, LensDistortion::opencv(d));
    for (const Eigen::Vector2d& p : imageGrid()) {
      EXPECT_LT((cam.distort(p) - opencvDistort(d, p)).norm(), 1e-9) << d.size() << " coefficients";
      const auto back = cam.undistort(cam.distort(p));
      ASSERT_TRUE(back) << p.transpose();
      EXPECT_LT((*back - p).norm(), 1e-8) << d.size() << " coefficients";
    }
  }
}

TEST(Lens, UndistortionAgreesWithOpenCVs) {
  const std::vector<double> d = {-0.2651, -0.0466, 0.00183, -0.000315, 0.2521};
  const CalibratedCamera cam(kCamera, LensDistortion::opencv(d));
  const cv::Matx33d K = cv::Matx33d(cam.pinhole.fx, 0, cam.pinhole.cx, 0, cam.pinhole.fy, cam.pinhole.cy, 0, 0, 1);
  std::vector<cv::Point2d> seen, ideal;
  for (const Eigen::Vector2d& p : imageGrid()) seen.emplace_back(p.x(), p.y());
  cv::undistortPoints(seen, ideal, K, d, cv::noArray(), K,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
  for (std::size_t i = 0; i < seen.size(); ++i) {
    const auto u = cam.undistort({seen[i].x, seen[i].y});
    ASSERT_TRUE(u);
    EXPECT_LT((*u - Eigen::Vector2d(ideal[i].x, ideal[i].y)).norm(), 1e-6) << i;
  }
}

TEST(Lens, VispModelUsesKudOneWayAndKduTheOther) {
  // ViSP 3.5's own conversions of this camera: vpMeterPixelConversion of the
  // normalised point (0.3, -0.2) and vpPixelMeterConversion of pixel (50, 400).
  const CalibratedCamera cam(PinholeCamera(598.5, 599.5, 320.5, 239.5, 640, 480), LensDistortion::visp(-0.21, 0.24));
  const Eigen::Vector2d u = cam.distort(cam.pinhole.normalizedToPixel({0.3, -0.2}));
  EXPECT_NEAR(u.x(), 495.148285, 1e-6);
  EXPECT_NEAR(u.y(), 122.873270, 1e-6);
  const Eigen::Vector2d x = cam.pinhole.pixelToNormalized(*cam.undistort({50, 400}));
  EXPECT_NEAR(x.x(), -0.481895475886, 1e-9);
  EXPECT_NEAR(x.y(), 0.285453638920, 1e-9);
}

TEST(Lens, NoDistortionChangesNothing) {
  for (const LensDistortion& l : {LensDistortion::none(), LensDistortion::opencv({0, 0, 0, 0, 0}), LensDistortion::visp(0, 0)}) {
    const CalibratedCamera cam(kCamera, l);
    EXPECT_FALSE(cam.distorted());
    EXPECT_EQ(cam.distort(Eigen::Vector2d(10.25, 400.5)), Eigen::Vector2d(10.25, 400.5));
  }
}

TEST(Lens, BadCoefficientsAreRefused) {
  EXPECT_TRUE(contains(errorOf([] { LensDistortion::opencv({0.1, 0.2, 0.3}); }), "4, 5, 8 or 12"));
  EXPECT_TRUE(contains(errorOf([] { LensDistortion::opencv(std::vector<double>(14, 0.0)); }), "tilted"));
  EXPECT_TRUE(contains(errorOf([] { LensDistortion::opencv({0.1, NAN, 0, 0}); }), "not finite"));
  EXPECT_TRUE(contains(errorOf([] { LensDistortion::visp(INFINITY, 0); }), "finite"));
}

TEST(Lens, FramesAreUndistortedToThePinholeView) {
  // The observed frame of a smooth ideal image f: O(p) = f(undistort(p)).
  const CalibratedCamera cam(kCamera, LensDistortion::opencv({-0.2651, -0.0466, 0.00183, -0.000315, 0.2521}));
  auto f = [](const Eigen::Vector2d& p) { return 128 + 60 * std::sin(p.x() / 23.0) * std::cos(p.y() / 31.0); };
  cv::Mat observed(480, 640, CV_32F);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) observed.at<float>(y, x) = static_cast<float>(f(*cam.undistort({x, y})));
  const cv::Mat ideal = FrameUndistorter(cam)(observed);
  ASSERT_EQ(ideal.type(), CV_32F);
  double worst = 0;
  int compared = 0;
  for (int y = 0; y < 480; y += 7)
    for (int x = 0; x < 640; x += 7) {
      const Eigen::Vector2d d = cam.distort(Eigen::Vector2d(x, y));
      if (!cam.pinhole.contains(d, 1)) continue;  // the lens did not see it
      worst = std::max(worst, std::abs(static_cast<double>(ideal.at<float>(y, x)) - f({x, y})));
      ++compared;
    }
  EXPECT_GT(compared, 4000);
  EXPECT_LT(worst, 0.5);  // bilinear interpolation of a smooth image, 1/32 px tables
  // Without the lens model the same frame is off by tens of gray levels at the edges.
  double off = 0;
  for (int y = 0; y < 480; y += 7)
    for (int x = 0; x < 640; x += 7) off = std::max(off, std::abs(static_cast<double>(observed.at<float>(y, x)) - f({x, y})));
  EXPECT_GT(off, 30);
  const FrameUndistorter undistort(cam);
  EXPECT_TRUE(contains(errorOf([&] { undistort(cv::Mat(240, 320, CV_8U)); }), "320x240"));
}

}  // namespace
}  // namespace invjac
