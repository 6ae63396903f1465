#include "invjac/geometry/pose.hpp"

#include <algorithm>
#include <cmath>

#include "invjac/core/angles.hpp"

namespace invjac {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Matrix3d rotationExp(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  const Eigen::Matrix3d W = skew(w);
  if (theta < 1e-8) return Eigen::Matrix3d::Identity() + W + 0.5 * W * W;
  const double a = std::sin(theta) / theta;
  const double b = (1.0 - std::cos(theta)) / (theta * theta);
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

double rotationAngle(const Eigen::Matrix3d& R) {
  // atan2 of (sin, cos) is accurate over the whole range, unlike acos.
  const Eigen::Vector3d s(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double sin_t = 0.5 * s.norm();
  const double cos_t = 0.5 * (R.trace() - 1.0);
  return std::atan2(sin_t, cos_t);
}

Eigen::Vector3d rotationLog(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d s(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double theta = rotationAngle(R);
  if (theta < 1e-8) return 0.5 * s;  // sin(theta)/theta ~ 1
  if (theta < kPi - 1e-4) return (theta / (2.0 * std::sin(theta))) * s;
  // Near pi the antisymmetric part vanishes: recover the axis from the
  // symmetric part, (R + R^T)/2 = cos(theta) I + (1 - cos(theta)) u u^T.
  // (Only the symmetric part: the antisymmetric one would bias u by
  // O(pi - theta).)
  const double c = std::cos(theta);
  const Eigen::Matrix3d B = (0.5 * (R + R.transpose()) - c * Eigen::Matrix3d::Identity()) / (1.0 - c);
  int k = 0;
  B.diagonal().maxCoeff(&k);
  Eigen::Vector3d u = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
  u.normalize();
  // Fix the sign with the (small) antisymmetric part when it is informative.
  if (u.dot(s) < 0) u = -u;
  return theta * u;
}

Pose Pose::fromThetaU(const Eigen::Vector3d& t, const Eigen::Vector3d& theta_u) {
  return Pose(rotationExp(theta_u), t);
}

namespace {
// Left Jacobian of SO(3): V(w) with t = V v in the SE(3) exponential.
Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  const Eigen::Matrix3d W = skew(w);
  if (theta < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  const double t2 = theta * theta;
  const double b = (1.0 - std::cos(theta)) / t2;
  const double c = (theta - std::sin(theta)) / (t2 * theta);
  return Eigen::Matrix3d::Identity() + b * W + c * W * W;
}
}  // namespace

Pose Pose::exp(const Vector6d& xi) {
  const Eigen::Vector3d v = xi.head<3>();
  const Eigen::Vector3d w = xi.tail<3>();
  return Pose(rotationExp(w), leftJacobian(w) * v);
}

Vector6d Pose::log() const {
  const Eigen::Vector3d w = rotationLog(R_);
  Vector6d xi;
  xi.head<3>() = leftJacobian(w).inverse() * t_;
  xi.tail<3>() = w;
  return xi;
}

Eigen::Matrix4d Pose::matrix() const {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = R_;
  M.topRightCorner<3, 1>() = t_;
  return M;
}

PoseError poseError(const Pose& a, const Pose& b) {
  const Pose d = a * b.inverse();
  return {d.translation().norm(), rotationAngle(d.rotation())};
}

}  // namespace invjac
