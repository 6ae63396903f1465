// Trajectory models: measured corner motion in range, target in view, smooth, seeded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "invjac/core/angles.hpp"
#include "invjac/scene/motion.hpp"

namespace invjac {
namespace {

std::vector<Corners> cornersOf(const std::vector<Pose>& poses, const PinholeCamera& cam, const PlanarTarget& t) {
  std::vector<Corners> c;
  for (const Pose& p : poses) c.push_back(projectCorners(cam, t, p));
  return c;
}

TEST(Motion, ParseNames) {
  for (const char* name : {"slow", "medium", "fast", "very-fast", "leave-view"})
    EXPECT_EQ(motionModelName(parseMotionModel(name)), name);
  EXPECT_THROW(parseMotionModel("warp-speed"), std::invalid_argument);
}

TEST(Motion, CornerMotionStaysInTheModelsRangeAndTargetInView) {
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  for (MotionModel m : {MotionModel::Slow, MotionModel::Medium, MotionModel::Fast, MotionModel::VeryFast}) {
    const MotionSpec spec = motionSpec(m);
    const std::vector<Pose> poses = generateTrajectory(cam, target, m, 120, 7);
    ASSERT_EQ(poses.size(), 120u);
    const auto c = cornersOf(poses, cam, target);
    double size = 0;
    for (std::size_t k = 0; k < c.size(); ++k) {
      for (const auto& p : c[k]) EXPECT_TRUE(cam.contains(p)) << motionModelName(m) << " frame " << k;
      size += (c[k][1] - c[k][0]).norm() / static_cast<double>(c.size());
      if (k == 0) continue;
      const double d = cornerDistance(c[k - 1], c[k]);
      EXPECT_GE(d, spec.min_px_per_frame - 0.05) << motionModelName(m) << " frame " << k;
      EXPECT_LE(d, spec.max_px_per_frame + 0.05) << motionModelName(m) << " frame " << k;
    }
    // Smooth: the image motion changes little from frame to frame, except
    // when the path turns back (which a bounded path must do often when fast).
    std::vector<double> accel;
    for (std::size_t k = 2; k < c.size(); ++k) {
      double a = 0;
      for (std::size_t i = 0; i < 4; ++i) a += (c[k][i] - 2 * c[k - 1][i] + c[k - 2][i]).squaredNorm();
      accel.push_back(std::sqrt(a / 4));
    }
    std::sort(accel.begin(), accel.end());
    EXPECT_LT(accel[accel.size() / 2], 0.25 * spec.max_px_per_frame) << motionModelName(m);
    EXPECT_LT(accel[accel.size() * 9 / 10], 0.9 * spec.max_px_per_frame) << motionModelName(m);
    EXPECT_GT(size, 180);  // about 250 px seen by the camera
    EXPECT_LT(size, 320);
  }
}

TEST(Motion, VeryFastRotatesAboutTheOpticalAxis) {
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  const auto c = cornersOf(generateTrajectory(cam, target, MotionModel::VeryFast, 120, 3), cam, target);
  double lo = 1e9, hi = -1e9;
  for (const auto& k : c) {
    const Eigen::Vector2d top = k[1] - k[0];
    const double a = std::atan2(top.y(), top.x()) / kDegree;
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  EXPECT_GT(hi - lo, 50.0);
  EXPECT_LT(std::max(std::abs(lo), std::abs(hi)), 75.0);
}

TEST(Motion, LeaveViewLeavesAndComesBack) {
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  const auto c = cornersOf(generateTrajectory(cam, target, MotionModel::LeaveView, 60, 1), cam, target);
  auto inside = [&](const Corners& k) {
    for (const auto& p : k)
      if (!cam.contains(p)) return false;
    return true;
  };
  auto outside = [&](const Corners& k) {
    for (const auto& p : k)
      if (p.x() < cam.width) return false;
    return true;
  };
  EXPECT_TRUE(inside(c.front()));
  EXPECT_TRUE(inside(c.back()));
  int out = 0;
  for (const auto& k : c) out += outside(k);
  EXPECT_GE(out, 5);
}

TEST(Motion, SeededAndValidated) {
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  const auto a = generateTrajectory(cam, target, MotionModel::Fast, 30, 5);
  const auto b = generateTrajectory(cam, target, MotionModel::Fast, 30, 5);
  const auto c = generateTrajectory(cam, target, MotionModel::Fast, 30, 6);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].matrix(), b[k].matrix());
  EXPECT_GT((a[10].matrix() - c[10].matrix()).norm(), 1e-3);
  EXPECT_THROW(generateTrajectory(cam, target, MotionModel::Fast, 1, 5), std::invalid_argument);
  // A tiny image cannot keep a 250 px target in view.
  EXPECT_THROW(generateTrajectory(PinholeCamera(500, 500, 50, 50, 100, 100), target, MotionModel::Slow, 10, 1),
               std::runtime_error);
}

}  // namespace
}  // namespace invjac
