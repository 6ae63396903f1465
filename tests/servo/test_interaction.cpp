// Interaction matrices against finite differences of what the camera sees.
#include <gtest/gtest.h>

#include "invjac/scene/view.hpp"
#include "invjac/servo/intensity_features.hpp"
#include "invjac/servo/intensity_laws.hpp"
#include "invjac/servo/interaction.hpp"
#include "invjac/servo/scenario.hpp"

namespace invjac {
namespace {

TEST(PointInteraction, MatchesFiniteDifferencesOfProjection) {
  const Eigen::Vector3d X(0.3, -0.2, 2.5);  // camera-frame point
  const Matrix26d L = pointInteractionMatrix(X.x() / X.z(), X.y() / X.z(), X.z());
  const double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Vector6d xi = Vector6d::Zero();
    xi(i) = h;
    // Camera moved by twist xi: the point seen from the new camera.
    const Eigen::Vector3d Xp = Pose::exp(xi).inverse() * X, Xm = Pose::exp(-xi).inverse() * X;
    const Eigen::Vector2d d = (Eigen::Vector2d(Xp.x() / Xp.z(), Xp.y() / Xp.z()) -
                               Eigen::Vector2d(Xm.x() / Xm.z(), Xm.y() / Xm.z())) / (2 * h);
    EXPECT_NEAR(d.x(), L(0, i), 1e-7) << "column " << i;
    EXPECT_NEAR(d.y(), L(1, i), 1e-7) << "column " << i;
  }
}

TEST(PointInteraction, RejectsBadDepth) {
  EXPECT_THROW(pointInteractionMatrix(0, 0, 0), std::invalid_argument);
  EXPECT_THROW(pointInteractionMatrix(0, 0, -1), std::invalid_argument);
  EXPECT_THROW(pointsInteractionMatrix(Eigen::VectorXd::Zero(4), {1.0}), std::invalid_argument);
}

TEST(PlaneDepth, IsTheDepthOfTheTargetPlane) {
  const Pose cMo = Pose::fromThetaU(Eigen::Vector3d(0.1, 0.2, 3), Eigen::Vector3d(0.3, -0.2, 0.1));
  const Eigen::Vector3d X = cMo * Eigen::Vector3d(0.2, -0.3, 0);
  EXPECT_NEAR(planeDepth(cMo, X.x() / X.z(), X.y() / X.z()), X.z(), 1e-12);
  EXPECT_THROW(planeDepth(Pose::fromThetaU(Eigen::Vector3d(0, 0, -3), Eigen::Vector3d::Zero()), 0, 0),
               std::invalid_argument);
}

TEST(LuminanceInteraction, MatchesFiniteDifferencesOfRenderedViews) {
  const Scenario sc = paperScenario("paper-rot50");
  const PinholeCamera cam = downscaledCamera(sc.camera, 2);
  const ViewRenderer renderer(cam, *sc.target, servoRenderOptions());
  IntensityLayout layout;
  layout.grid = 16;
  layout.blur_sigma_px = 3;
  const IntensityFeatures f(cam, *sc.target, sc.desired_cMo, layout);
  const Eigen::MatrixXd L = luminanceInteractionMatrix(f, f.smooth(renderer.renderFloat(sc.desired_cMo)), sc.desired_cMo);
  ASSERT_EQ(L.rows(), f.size());
  ASSERT_EQ(L.cols(), 6);
  // Steps small against the smoothing but well above interpolation noise.
  const double steps[6] = {1e-2, 1e-2, 3e-2, 4e-3, 4e-3, 1e-2};
  for (int i = 0; i < 6; ++i) {
    Vector6d xi = Vector6d::Zero();
    xi(i) = steps[i];
    const Eigen::VectorXd d = (f.extract(renderer.renderFloat(applyTwist(sc.desired_cMo, xi))) -
                               f.extract(renderer.renderFloat(applyTwist(sc.desired_cMo, -xi)))) / (2 * steps[i]);
    // Gain along the model column (a wrong depth or focal shows here) and
    // the cosine with it; the part of d off the column is interpolation
    // noise of the rendered views, which is largest for tz and wz (flows
    // vanishing at the image centre, ~0.4 px at the grid edge): measured
    // gains 0.996-1.011, cosines >= 0.97.
    const double gain = d.dot(L.col(i)) / L.col(i).squaredNorm();
    const double cosine = d.dot(L.col(i)) / (d.norm() * L.col(i).norm());
    EXPECT_NEAR(gain, 1.0, 0.05) << "column " << i;
    EXPECT_GT(cosine, 0.95) << "column " << i;
  }
}

}  // namespace
}  // namespace invjac
