// Pinhole camera: projection, pixel <-> normalised coordinates, validation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "invjac/core/random.hpp"
#include "invjac/geometry/camera.hpp"

namespace invjac {
namespace {

TEST(Camera, PixelNormalizedRoundTrip) {
  const PinholeCamera cam(520.5, 498.25, 321.7, 238.2, 640, 480);
  Rng rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d p(rng.uniform(-100, 740), rng.uniform(-100, 580));
    EXPECT_LT((cam.normalizedToPixel(cam.pixelToNormalized(p)) - p).norm(), 1e-12);
    const Eigen::Vector2d xn(rng.uniform(-1, 1), rng.uniform(-1, 1));
    EXPECT_LT((cam.pixelToNormalized(cam.normalizedToPixel(xn)) - xn).norm(), 1e-15);
  }
  EXPECT_LT((cam.pixelToNormalized({321.7, 238.2})).norm(), 1e-15);  // principal point
}

TEST(Camera, ProjectionMatchesK) {
  const PinholeCamera cam(500, 510, 319.5, 239.5, 640, 480);
  const Eigen::Vector3d X(0.3, -0.2, 2.5);
  const Eigen::Vector3d h = cam.K() * X;
  EXPECT_LT((cam.project(X) - h.hnormalized()).norm(), 1e-12);
  EXPECT_NEAR(cam.project(X).x(), 319.5 + 500 * 0.3 / 2.5, 1e-12);
  // Scaling a point along its ray does not move its image.
  EXPECT_LT((cam.project(3.0 * X) - cam.project(X)).norm(), 1e-12);
}

TEST(Camera, ContainsUsesPixelEdges) {
  const PinholeCamera cam;  // 640x480
  EXPECT_TRUE(cam.contains({-0.5, -0.5}));
  EXPECT_TRUE(cam.contains({639.5, 479.5}));
  EXPECT_FALSE(cam.contains({-0.51, 10}));
  EXPECT_FALSE(cam.contains({10, 479.51}));
  EXPECT_FALSE(cam.contains({5, 5}, 6));
  EXPECT_TRUE(cam.contains({5.5, 5.5}, 6));
}

TEST(Camera, ValidateNamesTheBadField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto message = [](const PinholeCamera& c) {
    try {
      c.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(PinholeCamera()), "");
  EXPECT_NE(message(PinholeCamera(0, 500, 320, 240, 640, 480)).find("fx"), std::string::npos);
  EXPECT_NE(message(PinholeCamera(500, -1, 320, 240, 640, 480)).find("fy"), std::string::npos);
  EXPECT_NE(message(PinholeCamera(500, 500, nan, 240, 640, 480)).find("cx"), std::string::npos);
  EXPECT_NE(message(PinholeCamera(500, 500, 320, 240, 0, 480)).find("width"), std::string::npos);
  EXPECT_NE(message(PinholeCamera(500, 500, 320, 240, 640, -5)).find("height"), std::string::npos);
}

}  // namespace
}  // namespace invjac
