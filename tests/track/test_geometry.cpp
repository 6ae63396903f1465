// Quads, homographies from 4 corners and the checks the tracker relies on.
#include <gtest/gtest.h>

#include <stdexcept>

#include "invjac/track/homography.hpp"
#include "invjac/track/warp.hpp"

namespace invjac {
namespace {

TEST(Homography, MapsTheFourCornersExactly) {
  const Corners from = rectangleQuad(100, 80);
  const Corners to = {Eigen::Vector2d(12, 20), Eigen::Vector2d(130, 8), Eigen::Vector2d(150, 110), Eigen::Vector2d(5, 95)};
  const Eigen::Matrix3d H = homographyFromQuads(from, to);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_LT((applyHomography(H, from[i]) - to[i]).norm(), 1e-9);
  EXPECT_NEAR(H(2, 2), 1.0, 1e-12);
}

TEST(Homography, DegenerateQuadsAreRejected) {
  const Corners line = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1), Eigen::Vector2d(2, 2), Eigen::Vector2d(0, 5)};
  EXPECT_THROW(homographyFromQuads(rectangleQuad(10, 10), line), std::invalid_argument);
  EXPECT_EQ(checkQuad(line).defect, QuadDefect::Collinear);
  EXPECT_NE(checkQuad(line).message.find("collinear"), std::string::npos);
  const Corners bowtie = {Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 10), Eigen::Vector2d(10, 0), Eigen::Vector2d(0, 10)};
  EXPECT_EQ(checkQuad(bowtie).defect, QuadDefect::NotConvex);
  const Corners mirrored = {Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 10), Eigen::Vector2d(10, 10), Eigen::Vector2d(10, 0)};
  EXPECT_EQ(checkQuad(mirrored).defect, QuadDefect::Mirrored);
  EXPECT_NE(checkQuad(mirrored).message.find("order"), std::string::npos);
  EXPECT_TRUE(checkQuad(rectangleQuad(10, 10)).ok());
  EXPECT_TRUE(checkQuad(rectangleQuad(10, 10)).message.empty());
  EXPECT_EQ(checkQuad(rectangleQuad(2, 2), 16.0).defect, QuadDefect::TooSmall);
  EXPECT_NEAR(quadArea(rectangleQuad(10, 20)), 200.0, 1e-12);
}

TEST(Homography, ParseQuadExplainsItsErrors) {
  const Corners q = parseQuad("1,2, 3,4,5,6,7,8.5");
  EXPECT_DOUBLE_EQ(q[3].y(), 8.5);
  EXPECT_DOUBLE_EQ(q[1].x(), 3.0);
  try {
    parseQuad("1,2,3");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 8"), std::string::npos);
  }
  EXPECT_THROW(parseQuad("1,2,3,4,5,6,7,x"), std::invalid_argument);
  EXPECT_THROW(parseQuad("1,2,3,4,5,6,7,8abc"), std::invalid_argument);
}

TEST(Homography, CornerErrorIsRmsOverCorners) {
  const Corners a = rectangleQuad(10, 10);
  Corners b = a;
  b[0] += Eigen::Vector2d(3, 4);  // 5 px on one corner: sqrt(25 / 4)
  EXPECT_NEAR(cornerError(a, b), 2.5, 1e-12);
}

TEST(Warp, HomographyPerturbAndCorrectAreInverse) {
  const HomographyWarp w(200, 150);
  const Corners corners = {Eigen::Vector2d(100, 90), Eigen::Vector2d(310, 80), Eigen::Vector2d(320, 250), Eigen::Vector2d(95, 240)};
  const WarpState s = w.fromCorners(corners);
  EXPECT_LT(cornerError(w.imageCorners(s), corners), 1e-9);
  Eigen::VectorXd d(8);
  d << 5, -3, 2, 7, -6, 1, 4, -2;
  const WarpState p = w.perturb(s, d);
  const WarpState back = w.correct(p, s, d);
  EXPECT_LT(cornerError(w.imageCorners(back), corners), 1e-9);
  // Perturbing the identity reference moves the reference corners by d.
  const WarpState moved = w.perturb(WarpState{}, d);
  EXPECT_NEAR(w.imageCorners(moved)[2].x(), 200 - 6, 1e-9);
  EXPECT_NEAR(w.cornerMotion(s, d), d.norm() / 2, 1e-12);
}

TEST(Warp, PoseWarpRoundTrips) {
  const PinholeCamera cam(500, 500, 319.5, 239.5, 640, 480);
  const PoseWarp w(200, 200, cam, 1.0, 1.0);
  const Pose cMo = Pose::fromThetaU(Eigen::Vector3d(0.1, -0.05, 2.5), Eigen::Vector3d(0.2, -0.1, 0.3));
  const WarpState s = w.fromPose(cMo);
  // PnP from the projected corners recovers the pose.
  const WarpState r = w.fromCorners(w.imageCorners(s));
  EXPECT_LT(cornerError(w.imageCorners(r), w.imageCorners(s)), 1e-6);
  EXPECT_LT(poseError(r.cMo, cMo).translation_m, 1e-6);
  Vector6d d;
  d << 0.02, -0.01, 0.05, 0.01, 0.02, -0.03;
  const WarpState back = w.correct(w.perturb(s, d), s, d);
  EXPECT_LT(poseError(back.cMo, cMo).translation_m, 1e-9);
  EXPECT_LT(poseError(back.cMo, cMo).rotation_rad, 1e-9);
  // A pose's homography, at any scale and sign, gives the pose back.
  for (double scale : {1.0, 3.7, -0.02}) {
    const Pose p = w.poseFromHomography(scale * s.H, Pose());
    EXPECT_LT(poseError(p, cMo).translation_m, 1e-9) << scale;
    EXPECT_LT(poseError(p, cMo).rotation_rad, 1e-9) << scale;
  }
  EXPECT_THROW(PoseWarp(200, 200, cam, 0.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace invjac
