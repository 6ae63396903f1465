// SE(3)/SO(3) exponential and logarithm, twists and pose errors.
#include <gtest/gtest.h>

#include <cmath>

#include "invjac/core/angles.hpp"
#include "invjac/core/random.hpp"
#include "invjac/geometry/pose.hpp"

namespace invjac {
namespace {

Eigen::Vector3d randomUnit(Rng& rng) {
  Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
  return v.normalized();
}

bool isRotation(const Eigen::Matrix3d& R) {
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-12 && std::abs(R.determinant() - 1) < 1e-12;
}

TEST(Rotation, ExpLogRoundTripOverTheWholeRange) {
  Rng rng(3);
  for (int i = 0; i < 2000; ++i) {
    const double angle = rng.uniform(0, kPi * (1 - 1e-9));
    const Eigen::Vector3d w = angle * randomUnit(rng);
    const Eigen::Matrix3d R = rotationExp(w);
    ASSERT_TRUE(isRotation(R));
    EXPECT_LT((rotationLog(R) - w).norm(), 1e-8 * std::max(1.0, 1.0 / (kPi - angle + 1e-3))) << "angle " << angle;
    EXPECT_NEAR(rotationAngle(R), angle, 1e-9);
  }
}

TEST(Rotation, LogNearPiRecoversTheRotation) {
  // Near pi theta-u is ambiguous in sign (u pi and -u pi are the same
  // rotation), so compare the rotations, and the angle.
  Rng rng(5);
  for (double eps : {0.0, 1e-12, 1e-9, 1e-6, 1e-5, 1e-4, 1e-3}) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d u = randomUnit(rng);
      const Eigen::Matrix3d R = rotationExp((kPi - eps) * u);
      const Eigen::Vector3d w = rotationLog(R);
      EXPECT_NEAR(w.norm(), kPi - eps, 1e-7) << "eps " << eps;
      EXPECT_LT((rotationExp(w) - R).norm(), 1e-7) << "eps " << eps;
      if (eps >= 1e-6) {  // the sign is determined
        EXPECT_LT((w - (kPi - eps) * u).norm(), 1e-6) << "eps " << eps;
      }
    }
  }
}

TEST(Rotation, SmallAnglesAreExact) {
  for (double a : {0.0, 1e-15, 1e-10, 1e-8, 1e-6}) {
    const Eigen::Vector3d w = a * Eigen::Vector3d(0.6, -0.8, 0);
    const Eigen::Matrix3d R = rotationExp(w);
    EXPECT_TRUE(isRotation(R));
    EXPECT_LT((rotationLog(R) - w).norm(), 1e-15 + 1e-9 * a);
  }
}

TEST(Rotation, ExpMatchesEigenAngleAxis) {
  Rng rng(9);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d u = randomUnit(rng);
    const double a = rng.uniform(-3, 3);
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(a, u).toRotationMatrix();
    EXPECT_LT((rotationExp(a * u) - expected).norm(), 1e-12);
  }
}

TEST(Pose, ExpLogRoundTrip) {
  Rng rng(4);
  for (int i = 0; i < 1000; ++i) {
    Vector6d xi;
    for (int k = 0; k < 3; ++k) xi[k] = rng.uniform(-2, 2);
    xi.tail<3>() = rng.uniform(0, 3.0) * randomUnit(rng);
    const Pose P = Pose::exp(xi);
    ASSERT_TRUE(isRotation(P.rotation()));
    EXPECT_LT((P.log() - xi).norm(), 1e-9);
    EXPECT_LT((Pose::exp(P.log()).matrix() - P.matrix()).norm(), 1e-12);
  }
}

TEST(Pose, ExpIsConstantVelocityMotion) {
  // exp(xi) = lim (exp(xi/n))^n, and for pure translation it is the translation.
  Vector6d xi;
  xi << 0.3, -0.2, 0.5, 0.4, -0.7, 0.9;
  Pose small = Pose::exp(xi / 1024.0), acc;
  for (int i = 0; i < 1024; ++i) acc = acc * small;
  EXPECT_LT((acc.matrix() - Pose::exp(xi).matrix()).norm(), 1e-9);
  Vector6d v;
  v << 1, 2, 3, 0, 0, 0;
  EXPECT_LT((Pose::exp(v).translation() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
}

TEST(Pose, InverseAndComposition) {
  const Pose a = Pose::fromThetaU({0.1, 0.2, 3}, {0.3, -0.2, 0.5});
  const Pose b = Pose::fromThetaU({-1, 0.5, 0.2}, {-0.1, 0.9, 0.2});
  EXPECT_LT(((a * a.inverse()).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-14);
  EXPECT_LT(((a * b).matrix() - a.matrix() * b.matrix()).norm(), 1e-14);
  const Eigen::Vector3d p(0.3, -0.4, 0.5);
  EXPECT_LT((a * p - (a.rotation() * p + a.translation())).norm(), 1e-15);
  EXPECT_LT((Pose::fromThetaU({1, 2, 3}, {0.1, 0.2, 0.3}).thetaU() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-14);
}

TEST(Twist, MovingTheCameraForwardBringsTheTargetCloser) {
  // A camera moved by +0.5 m along its optical axis sees the target 0.5 m nearer.
  const Pose cMo = Pose::fromThetaU({0, 0, 2}, {0, 0, 0});
  Vector6d xi = Vector6d::Zero();
  xi[2] = 0.5;
  EXPECT_LT((applyTwist(cMo, xi).translation() - Eigen::Vector3d(0, 0, 1.5)).norm(), 1e-15);
  // Moving right (+x) shifts the target to the left in the camera frame.
  xi.setZero();
  xi[0] = 0.25;
  EXPECT_NEAR(applyTwist(cMo, xi).translation().x(), -0.25, 1e-15);
  // Rotating the camera by +w about its optical axis rotates the target by -w.
  xi.setZero();
  xi[5] = 0.3;
  EXPECT_NEAR(applyTwist(cMo, xi).thetaU().z(), -0.3, 1e-14);
}

TEST(PoseError, MeasuresTheRelativePose) {
  const Pose b = Pose::fromThetaU({0.1, 0.2, 3}, {0.3, -0.2, 0.5});
  EXPECT_NEAR(poseError(b, b).translation_m, 0.0, 1e-14);
  EXPECT_NEAR(poseError(b, b).rotation_rad, 0.0, 1e-12);
  Vector6d xi;
  xi << 0.01, 0, 0, 0, 0, 0.2;
  const Pose a = applyTwist(b, xi);  // a = exp(xi)^-1 b, so a b^-1 = exp(-xi)
  const PoseError e = poseError(a, b);
  EXPECT_NEAR(e.rotation_rad, 0.2, 1e-12);
  EXPECT_NEAR(e.translation_m, Pose::exp(xi).inverse().translation().norm(), 1e-15);
}

}  // namespace
}  // namespace invjac
