// Views of the planar target: homography, rendering and the fast sampling path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "invjac/core/angles.hpp"
#include "invjac/core/random.hpp"
#include "invjac/scene/view.hpp"
#include "../common/kernel_paths.hpp"

namespace invjac {
namespace {

// A few poses: frontal, rotated in plane, oblique, far (minified) and close.
std::vector<Pose> testPoses() {
  return {
      Pose::fromThetaU({0, 0, 2.0}, {0, 0, 0}),
      Pose::fromThetaU({0.1, -0.05, 2.5}, {0, 0, 40 * kDegree}),
      Pose::fromThetaU({-0.2, 0.1, 2.2}, {35 * kDegree, -20 * kDegree, 10 * kDegree}),
      Pose::fromThetaU({0.0, 0.0, 9.0}, {10 * kDegree, 15 * kDegree, -30 * kDegree}),
      Pose::fromThetaU({0.05, 0.02, 0.8}, {-5 * kDegree, 8 * kDegree, 0}),
  };
}

TEST(Homography, AgreesWithProjectedCorners) {
  const PinholeCamera cam(520, 510, 322.3, 236.1, 640, 480);
  const PlanarTarget target = PlanarTarget::builtin(0.8, 0.6);
  const double W = target.texture().cols, H = target.texture().rows;
  // Texture corners in pixel coordinates: the outer texel edges.
  const std::vector<Eigen::Vector2d> tex = {{-0.5, -0.5}, {W - 0.5, -0.5}, {W - 0.5, H - 0.5}, {-0.5, H - 0.5}};
  for (const Pose& cMo : testPoses()) {
    const Eigen::Matrix3d Hm = homographyFromPose(cam, target, cMo);
    const auto corners = projectCorners(cam, target, cMo);
    const auto c3 = target.corners();
    for (std::size_t i = 0; i < 4; ++i) {
      const Eigen::Vector3d p = Hm * tex[i].homogeneous();
      EXPECT_LT((p.hnormalized() - corners[i]).norm(), 1e-9);
      EXPECT_LT((cam.project(cMo * c3[i]) - corners[i]).norm(), 1e-12);
    }
    // An interior texel centre too: texture (u, v) -> plane -> camera -> pixel.
    const Eigen::Vector3d plane = target.textureToPlane() * Eigen::Vector3d(123, 45, 1);
    const Eigen::Vector2d expected = cam.project(cMo * Eigen::Vector3d(plane.x(), plane.y(), 0));
    EXPECT_LT(((Hm * Eigen::Vector3d(123, 45, 1)).hnormalized() - expected).norm(), 1e-9);
  }
}

TEST(Target, CornersAndTexelEdges) {
  const PlanarTarget target = PlanarTarget::builtin(1.2, 0.9);
  const auto c = target.corners();
  EXPECT_DOUBLE_EQ(c[0].x(), -0.6);
  EXPECT_DOUBLE_EQ(c[0].y(), -0.45);
  EXPECT_DOUBLE_EQ(c[2].x(), 0.6);
  EXPECT_DOUBLE_EQ(c[2].y(), 0.45);
  const double W = target.texture().cols, H = target.texture().rows;
  const Eigen::Vector3d tl = target.textureToPlane() * Eigen::Vector3d(-0.5, -0.5, 1);
  const Eigen::Vector3d br = target.textureToPlane() * Eigen::Vector3d(W - 0.5, H - 0.5, 1);
  EXPECT_NEAR(tl.x(), -0.6, 1e-12);
  EXPECT_NEAR(tl.y(), -0.45, 1e-12);
  EXPECT_NEAR(br.x(), 0.6, 1e-12);
  EXPECT_NEAR(br.y(), 0.45, 1e-12);
}

TEST(ViewRenderer, FastPathEqualsRenderAtPixelCentres) {
  const PinholeCamera cam;
  const ViewRenderer renderer(cam, PlanarTarget::builtin());
  Rng rng(7);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 500; ++k) points.emplace_back(rng.uniformInt(0, cam.width - 1), rng.uniformInt(0, cam.height - 1));
  for (const Pose& cMo : testPoses()) {
    const cv::Mat view = renderer.renderFloat(cMo);
    Eigen::VectorXf fast;
    renderer.sample(cMo, points, fast);
    ASSERT_EQ(fast.size(), static_cast<Eigen::Index>(points.size()));
    for (std::size_t k = 0; k < points.size(); ++k) {
      const float expected = view.at<float>(static_cast<int>(points[k].y()), static_cast<int>(points[k].x()));
      ASSERT_EQ(fast[static_cast<Eigen::Index>(k)], expected) << "point " << k;
    }
  }
}

// Poses from magnified to minified 20x, tilted up to 80 degrees (footprints
// past the filter's 8 taps), the target partly out of the view or behind.
std::vector<Pose> randomPoses(int count, unsigned seed) {
  Rng rng(seed);
  std::vector<Pose> poses;
  for (int k = 0; k < count; ++k) {
    const double z = rng.uniform(0.5, 12.0), tilt = rng.uniform(0, 80) * kDegree, az = rng.uniform(0, 2 * kPi);
    poses.push_back(Pose::fromThetaU({rng.uniform(-0.3, 0.3) * z, rng.uniform(-0.3, 0.3) * z, z},
                                     {tilt * std::cos(az), tilt * std::sin(az), rng.uniform(-kPi, kPi)}));
  }
  return poses;
}

double largestDifference(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

TEST(ViewRenderer, TheFourPixelFilterEqualsThePortablePathToTheBit) {
  const PinholeCamera cam;
  RenderOptions options;
  options.continuous_filter = true;
  const ViewRenderer renderer(cam, PlanarTarget::builtin(), options);
  const bool avx2 = useAvx2();
  for (const Pose& cMo : randomPoses(40, 3)) {
    setUseAvx2(false);
    const cv::Mat portable = renderer.renderFloat(cMo);
    setUseAvx2(true);
    const cv::Mat fast = renderer.renderFloat(cMo);
    ASSERT_EQ(largestDifference(portable, fast), 0.0) << "pose t=" << cMo.translation().transpose();
    // The one-point path (ViewRenderer::sample) is the portable one too.
    std::vector<Eigen::Vector2d> centres;
    for (int y = 0; y < cam.height; y += 7)
      for (int x = 0; x < cam.width; x += 3) centres.emplace_back(x, y);
    Eigen::VectorXf at;
    renderer.sample(cMo, centres, at);
    for (std::size_t k = 0; k < centres.size(); ++k)
      ASSERT_EQ(at[static_cast<Eigen::Index>(k)],
                fast.at<float>(static_cast<int>(centres[k].y()), static_cast<int>(centres[k].x())));
  }
  setUseAvx2(avx2);
}

TEST(ViewRenderer, ARegionHoldsThatPartOfTheWholeView) {
  const PinholeCamera cam;
  for (const bool continuous : {false, true}) {
    RenderOptions options;
    options.continuous_filter = continuous;
    const ViewRenderer renderer(cam, PlanarTarget::builtin(), options);
    onEveryKernelPath([&] {
      for (const Pose& cMo : randomPoses(6, 5)) {
        const cv::Mat whole = renderer.renderFloat(cMo);
        for (const cv::Rect& box : {cv::Rect(0, 0, cam.width, cam.height), cv::Rect(13, 7, 101, 57),
                                    cv::Rect(cam.width - 3, cam.height - 2, 3, 2), cv::Rect(0, 200, cam.width, 1)})
          ASSERT_EQ(largestDifference(renderer.renderFloat(cMo, box), whole(box)), 0.0) << box;
      }
    });
  }
  const ViewRenderer renderer(cam, PlanarTarget::builtin());
  const Pose cMo = testPoses()[0];
  for (const cv::Rect& bad : {cv::Rect(0, 0, 0, 5), cv::Rect(-1, 0, 10, 10), cv::Rect(600, 400, 41, 10)})
    EXPECT_THROW(renderer.renderFloat(cMo, bad), std::invalid_argument) << bad;
}

TEST(ViewRenderer, FastPathAgreesWithRenderThenSampleAtSubpixelPoints) {
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  const ViewRenderer renderer(cam, target);
  Rng rng(11);
  for (const Pose& cMo : testPoses()) {
    // A far view has detail at the pixel scale, where interpolating pixels
    // cannot recover the view between them; compare where it is resolved.
    if (cMo.translation().z() > 5) continue;
    // Points spread over the target's image, away from its border.
    const Eigen::Matrix3d H = homographyFromPose(cam, target, cMo);
    std::vector<Eigen::Vector2d> points;
    while (points.size() < 400) {
      const Eigen::Vector2d uv(rng.uniform(20, 490), rng.uniform(20, 490));
      const Eigen::Vector2d p = (H * uv.homogeneous()).hnormalized();
      if (cam.contains(p, 2)) points.push_back(p);
    }
    const cv::Mat view = renderer.renderFloat(cMo);
    Eigen::VectorXf fast, rendered;
    renderer.sample(cMo, points, fast);
    sampleBilinear(view, points, rendered);
    // Bilinear interpolation of the rendered pixels differs from the exact
    // view between pixel centres only by the view's detail near the pixel
    // scale; the texture's standard deviation is 45.
    const double mad = (fast - rendered).cwiseAbs().mean();
    EXPECT_LT(mad, 4.0) << "pose t=" << cMo.translation().transpose();
  }
}

TEST(ViewRenderer, ContinuousFilterIsContinuousAtAFrontoParallelView) {
  // Minified (512 texels on ~170 px): the anisotropic filter is in use.
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  RenderOptions continuous;
  continuous.continuous_filter = true;
  const Pose front = Pose::fromThetaU({0, 0, 3}, {0, 0, 0});
  const Pose tilted = Pose::fromThetaU({0, 0, 3}, {0, 1e-7, 0});
  const auto maxDiff = [](const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); };
  const ViewRenderer legacy(cam, target), smooth(cam, target, continuous);
  // The tap count jumps from 1 to 2 at an infinitesimal tilt...
  EXPECT_GT(maxDiff(legacy.renderFloat(front), legacy.renderFloat(tilted)), 1.0);
  // ...unless the filter blends it; and at the isotropic view both agree
  // inside the target (the continuous view also antialiases its edges: the
  // next test).
  EXPECT_LT(maxDiff(smooth.renderFloat(front), smooth.renderFloat(tilted)), 1e-3);
  const cv::Rect inside(238, 158, 163, 163);  // the target spans 236.2 to 402.8 px
  EXPECT_LT(maxDiff(smooth.renderFloat(front)(inside), legacy.renderFloat(front)(inside)), 1e-3);
  // Oblique views stay close to the legacy filter (same footprints, blended tap counts).
  const Pose oblique = Pose::fromThetaU({0, 0, 3}, {0.6, 0.2, 0.1});
  cv::Mat diff;
  cv::absdiff(smooth.renderFloat(oblique), legacy.renderFloat(oblique), diff);
  EXPECT_LT(cv::mean(diff)[0], 2.0);
}

// The target's edges cross the pixel centres continuously: a pixel takes
// its share of the target, so moving the target by a hundredth of a pixel
// changes the view by at most a hundredth of the texture-to-background step
// (the legacy view flips whole pixels, here a column of 167).
TEST(ViewRenderer, ContinuousFilterMovesTheTargetEdgesContinuously) {
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  RenderOptions continuous;
  continuous.continuous_filter = true;
  const ViewRenderer legacy(cam, target), smooth(cam, target, continuous);
  double smooth_step = 0, legacy_step = 0;
  // The left edge from 236.17 px to 235.87 px, across the pixel centre 236.
  cv::Mat smooth_prev, legacy_prev;
  for (int k = 0; k <= 30; ++k) {
    const Pose cMo = Pose::fromThetaU({-0.01 * k * 3.0 / 500.0, 0, 3}, {0, 0, 0});
    const cv::Mat s = smooth.renderFloat(cMo), l = legacy.renderFloat(cMo);
    if (k > 0) {
      smooth_step = std::max(smooth_step, cv::norm(s, smooth_prev, cv::NORM_INF));
      legacy_step = std::max(legacy_step, cv::norm(l, legacy_prev, cv::NORM_INF));
    }
    smooth_prev = s, legacy_prev = l;
  }
  EXPECT_GT(legacy_step, 20.0);
  EXPECT_LT(smooth_step, 3.0);
}

TEST(ViewRenderer, PointsOutsideImageGetOutsideValue) {
  const PinholeCamera cam;
  const ViewRenderer renderer(cam, PlanarTarget::builtin());
  const std::vector<Eigen::Vector2d> points = {{-1, 10}, {10, -0.6}, {640, 10}, {10, 479.6}, {320, 240}};
  Eigen::VectorXf out;
  renderer.sample(Pose::fromThetaU({0, 0, 2}, {0, 0, 0}), points, out, -7.0f);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(out[k], -7.0f);
  EXPECT_NE(out[4], -7.0f);
}

TEST(ViewRenderer, BackgroundOutsideTargetAndBehindCamera) {
  const PinholeCamera cam;
  RenderOptions options;
  options.background = 77.0f;
  const ViewRenderer renderer(cam, PlanarTarget::builtin(0.5, 0.5), options);
  // Target far to the side: the whole view is background.
  const cv::Mat side = renderer.renderFloat(Pose::fromThetaU({50, 0, 2}, {0, 0, 0}));
  double lo, hi;
  cv::minMaxLoc(side, &lo, &hi);
  EXPECT_EQ(lo, 77.0);
  EXPECT_EQ(hi, 77.0);
  // Target behind the camera: never drawn.
  const cv::Mat behind = renderer.renderFloat(Pose::fromThetaU({0, 0, -2}, {0, 0, 0}));
  cv::minMaxLoc(behind, &lo, &hi);
  EXPECT_EQ(lo, 77.0);
  EXPECT_EQ(hi, 77.0);
}

TEST(ViewRenderer, BackgroundImage) {
  const PinholeCamera cam(300, 300, 79.5, 59.5, 160, 120);
  RenderOptions options;
  options.background_image = cv::Mat(120, 160, CV_8U);
  cv::randu(options.background_image, 0, 255);
  const cv::Mat bg = options.background_image.clone();
  const ViewRenderer renderer(cam, PlanarTarget::builtin(0.5, 0.5), options);
  const Pose cMo = Pose::fromThetaU({0, 0, 3}, {0, 0, 0.3});
  const cv::Mat view = renderer.render(cMo);
  const auto corners = projectCorners(cam, renderer.target(), cMo);
  int off = 0;
  for (int y = 0; y < view.rows; ++y)
    for (int x = 0; x < view.cols; ++x) {
      // Pixels well outside the target's bounding box show the background image.
      double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
      for (const auto& c : corners) {
        xmin = std::min(xmin, c.x()), xmax = std::max(xmax, c.x());
        ymin = std::min(ymin, c.y()), ymax = std::max(ymax, c.y());
      }
      if (x < xmin - 1 || x > xmax + 1 || y < ymin - 1 || y > ymax + 1) {
        ASSERT_EQ(view.at<unsigned char>(y, x), bg.at<unsigned char>(y, x));
        ++off;
      }
    }
  EXPECT_GT(off, 1000);
  // The fast path agrees, including between pixels of the background.
  Eigen::VectorXf v;
  renderer.sample(cMo, {{2.5, 3.0}}, v);
  EXPECT_NEAR(v[0], 0.5f * (bg.at<unsigned char>(3, 2) + bg.at<unsigned char>(3, 3)), 1e-4);
  RenderOptions wrong;
  wrong.background_image = cv::Mat(10, 10, CV_8U, cv::Scalar(0));
  EXPECT_THROW(ViewRenderer(cam, PlanarTarget::builtin(), wrong), std::invalid_argument);
}

TEST(SampleBilinear, InterpolatesAndRejectsOutside) {
  cv::Mat img = (cv::Mat_<float>(2, 3) << 0, 10, 20, 30, 40, 50);
  float v = -1;
  ASSERT_TRUE(sampleBilinear(img, 0.5, 0.5, &v));
  EXPECT_FLOAT_EQ(v, 20.0f);
  ASSERT_TRUE(sampleBilinear(img, 2.0, 1.0, &v));  // the last pixel centre is inside
  EXPECT_FLOAT_EQ(v, 50.0f);
  ASSERT_TRUE(sampleBilinear(img, 1.25, 0.0, &v));
  EXPECT_FLOAT_EQ(v, 12.5f);
  v = -1;
  EXPECT_FALSE(sampleBilinear(img, 2.01, 0.5, &v));
  EXPECT_FALSE(sampleBilinear(img, -0.01, 0.5, &v));
  EXPECT_FALSE(sampleBilinear(img, 0.5, std::nan(""), &v));
  EXPECT_EQ(v, -1.0f);
  cv::Mat img8;
  img.convertTo(img8, CV_8U);
  ASSERT_TRUE(sampleBilinear(img8, 0.5, 0.5, &v));
  EXPECT_FLOAT_EQ(v, 20.0f);
  EXPECT_THROW(sampleBilinear(cv::Mat(2, 2, CV_16U), 0.5, 0.5, &v), std::invalid_argument);
}

}  // namespace
}  // namespace invjac
