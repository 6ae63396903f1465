// The goal is an attractor of J⊕ on intensities on scenes unlike the paper's
// (textures, depths 0.3-3 m, a target filling the view, an oblique desired
// view), with ranges that follow the scene; and the roll search works when
// the target fills the view.
//
// Kept cheap (it runs under the sanitizers too): 320x240 cameras (160x120
// working views) and the default cascade with a fifth of its samples.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "invjac/core/angles.hpp"
#include "invjac/core/random.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/loop.hpp"
#include "invjac/servo/scenario.hpp"

namespace invjac {
namespace {

// A painting-like texture: smooth blobs of every size on a gradient.
cv::Mat paintingTexture(std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat t(256, 320, CV_32F);
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) t.at<float>(y, x) = static_cast<float>(90 + 0.2 * x + 0.1 * y);
  for (int k = 0; k < 80; ++k) {
    const cv::Point c(static_cast<int>(rng.uniform(0, t.cols)), static_cast<int>(rng.uniform(0, t.rows)));
    const int r = static_cast<int>(rng.uniform(4, 40));
    cv::circle(t, c, r, cv::Scalar(rng.uniform(-60, 60)), cv::FILLED, cv::LINE_AA);
    cv::circle(t, c, r / 2, cv::Scalar(rng.uniform(0, 255)), cv::FILLED, cv::LINE_AA);
  }
  cv::GaussianBlur(t, t, cv::Size(0, 0), 1.5);
  cv::Mat out;
  t.convertTo(out, CV_8U);
  return out;
}

struct Scene {
  const char* name;
  Scenario scenario;
};

Scenario scene(const PinholeCamera& camera, std::shared_ptr<const PlanarTarget> target, double depth,
               const Eigen::Vector3d& tilt_deg) {
  Scenario s;
  s.camera = camera;
  s.target = std::move(target);
  s.desired_cMo = Pose::fromThetaU(Eigen::Vector3d(0, 0, depth), tilt_deg * kDegree);
  // A tenth of the default samples per stage.
  s.intensity.stages = {IntensityStageOptions{}, IntensityStageOptions{}, IntensityStageOptions{}};
  s.intensity.stages[0].samples = 250;
  s.intensity.stages[1].samples = 200;
  s.intensity.stages[2].samples = 150;
  s.validate();
  return s;
}

std::vector<Scene> scenes() {
  const PinholeCamera cam(500, 500, 159.5, 119.5, 320, 240);
  const auto builtin = [](double w, double h) { return std::make_shared<const PlanarTarget>(PlanarTarget::builtin(w, h)); };
  const auto painting = [](double w, double h) {
    return std::make_shared<const PlanarTarget>(paintingTexture(5), w, h);
  };
  return {
      {"builtin 1 m at 3 m", scene(cam, builtin(1.0, 1.0), 3.0, Eigen::Vector3d::Zero())},
      {"painting filling the view at 0.3 m", scene(cam, painting(0.3, 0.24), 0.3, Eigen::Vector3d::Zero())},
      {"painting 0.2 m at 0.6 m", scene(cam, painting(0.2, 0.16), 0.6, Eigen::Vector3d::Zero())},
      {"builtin at 1 m, desired view tilted 30 deg", scene(cam, builtin(0.5, 0.5), 1.0, Eigen::Vector3d(30, 0, 0))},
  };
}

// 0.5° about a random axis through the camera centre and 5 mm in a random direction.
Pose smallDisplacement(int trial) {
  Rng rng = Rng::stream(11, static_cast<std::uint64_t>(trial));
  const Eigen::Vector3d axis = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
  const Eigen::Vector3d dir = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
  return Pose(rotationExp(0.5 * kDegree * axis), 0.005 * dir);
}

TEST(GoalStability, JPlusIntensityConvergesFromHalfADegreeToUnderAMillimetre) {
  for (const Scene& s : scenes()) {
    const Scenario& sc = s.scenario;
    const auto law = makeJPlusIntensityLaw(sc.context(), intensityOptionsFor(sc.context()));
    ServoOptions o;
    o.max_iterations = 300;
    o.converged_translation_m = 0.001;
    o.converged_rotation_deg = 0.05;
    const int trials = std::getenv("INVJAC_SANITIZED") ? 1 : 2;
    for (int trial = 0; trial < trials; ++trial) {
      auto copy = law->clone();
      const Pose start = smallDisplacement(trial).inverse() * sc.desired_cMo;
      const ServoResult r = runServo(*copy, sc.camera, *sc.target, sc.desired_cMo, start, o);
      EXPECT_TRUE(r.converged()) << s.name << " trial " << trial << ": " << toString(r.stop_reason) << ", "
                                 << r.final_translation_error_m * 1000 << " mm, " << r.final_rotation_error_deg << " deg";
      EXPECT_LT(r.final_translation_error_m, 0.001) << s.name;
      EXPECT_LT(r.final_rotation_error_deg, 0.05) << s.name;
    }
  }
}

TEST(GoalStability, RollsAreRecoveredWhenTheTargetFillsTheView) {
  const Scene s = scenes()[1];
  const Scenario& sc = s.scenario;
  const auto law = makeJPlusIntensityLaw(sc.context(), intensityOptionsFor(sc.context()));
  ASSERT_TRUE(law->stages()[0].features->rollSafe());
  EXPECT_FALSE(law->stages()[2].features->rollSafe());  // the fine grid covers the whole view
  ServoOptions o;
  o.max_iterations = 200;
  for (const double roll : {45.0, -90.0, 135.0}) {
    auto copy = law->clone();
    const Pose cdMc(rotationExp(Eigen::Vector3d(0, 0, roll * kDegree)), Eigen::Vector3d(0.002, -0.001, 0.003));
    const ServoResult r = runServo(*copy, sc.camera, *sc.target, sc.desired_cMo, cdMc.inverse() * sc.desired_cMo, o);
    EXPECT_TRUE(r.converged()) << "roll " << roll << ": " << toString(r.stop_reason) << ", " << r.final_translation_error_m
                               << " m, " << r.final_rotation_error_deg << " deg";
  }
}

}  // namespace
}  // namespace invjac
