// The second renderer (ray caster) against the first (ViewRenderer) and
// against geometry: two independent implementations that agree where they
// should, and held-out sequences whose ground truth matches their frames.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "invjac/scene/heldout.hpp"
#include "invjac/scene/raycast.hpp"
#include "invjac/scene/sequence.hpp"
#include "invjac/scene/view.hpp"
#include "../common/datasets.hpp"
#include "../common/temp_dir.hpp"

namespace invjac {
namespace {

const PinholeCamera kCam(120, 120, 79.5, 59.5, 160, 120);

cv::Mat toFloat(const cv::Mat& m) {
  cv::Mat f;
  m.convertTo(f, CV_32F);
  return f;
}

// A smooth texture (no detail finer than the pixels) seen under a tilt: both
// renderers compute the same image up to their filtering.
TEST(Raycast, AgreesWithTheViewRendererOnASmoothTexture) {
  cv::Mat tex(64, 64, CV_8UC1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      tex.at<uchar>(y, x) = cv::saturate_cast<uchar>(128 + 60 * std::sin(x * 0.2) * std::cos(y * 0.15));
  const PlanarTarget target(tex, 1.0, 1.0);
  const Pose cMo = Pose::fromThetaU({0.05, -0.03, 2.0}, {0.3, -0.2, 0.4});
  RenderOptions vr_opt;
  vr_opt.background = 90;
  const cv::Mat a = ViewRenderer(kCam, target, vr_opt).renderFloat(cMo);
  RaycastLight flat;
  flat.ambient = 1.0;  // no shading: the ViewRenderer has none
  RaycastOptions ro;
  ro.background = 90;
  const cv::Mat b = raycastView(kCam, {{toFloat(tex), 1.0, 1.0, true}}, [&](double) { return PlanePoses{cMo}; }, flat, ro);
  // Inside the target, away from its edges (where coverage is filtered differently).
  const Corners q = projectCorners(kCam, target, cMo);
  cv::Mat mask(kCam.height, kCam.width, CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> poly;
  for (const auto& p : q) poly.emplace_back(static_cast<int>(p.x()), static_cast<int>(p.y()));
  cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 3);
  double sum = 0, worst = 0;
  int n = 0;
  for (int y = 0; y < kCam.height; ++y)
    for (int x = 0; x < kCam.width; ++x)
      if (mask.at<uchar>(y, x)) {
        const double d = std::abs(static_cast<double>(a.at<float>(y, x) - b.at<float>(y, x)));
        sum += d, worst = std::max(worst, d), ++n;
      }
  ASSERT_GT(n, 2000);
  EXPECT_LT(sum / n, 0.6);  // gray levels
  EXPECT_LT(worst, 4.0);
  // Outside the target both see the background.
  EXPECT_NEAR(b.at<float>(2, 2), 90.0f, 1e-4);
}

// A white square on black: the pixel at a projected corner is about a
// quarter covered, one at an edge half, whatever the pose; the target's
// edges are where the ground truth says.
TEST(Raycast, EdgesAndCornersLieWhereTheyProject) {
  const cv::Mat white(16, 16, CV_32FC1, cv::Scalar(200));
  RaycastLight flat;
  flat.ambient = 1.0;
  RaycastOptions ro;
  ro.background = 0;
  ro.supersampling = 8;
  // Fronto-parallel, corners at pixel centres (so coverage is exact).
  const double z = 2.0;
  const double w = 60.0 * z / kCam.fx;  // 60 px wide
  const Pose cMo = Pose::fromThetaU({0.0, 0.0, z}, {0, 0, 0});
  const cv::Mat img = raycastView(kCam, {{white, w, w, true}}, [&](double) { return PlanePoses{cMo}; }, flat, ro);
  // The square spans x in [79.5 - 30, 79.5 + 30] = [49.5, 109.5]: pixel 50..109 full, edges at pixel borders.
  EXPECT_NEAR(img.at<float>(59, 50), 200.0f, 1.0f);
  EXPECT_NEAR(img.at<float>(59, 49), 0.0f, 1.0f);
  // Shifted by half a pixel both ways, the left edge pixel is half covered
  // and the top-left corner pixel a quarter.
  const Pose half = Pose::fromThetaU({0.5 * z / kCam.fx, 0.5 * z / kCam.fy, z}, {0, 0, 0});
  const cv::Mat img2 = raycastView(kCam, {{white, w, w, true}}, [&](double) { return PlanePoses{half}; }, flat, ro);
  EXPECT_NEAR(img2.at<float>(59, 50), 100.0f, 8.0f);
  EXPECT_NEAR(img2.at<float>(30, 50), 50.0f, 8.0f);
}

// The nearest plane wins: a card in front hides the target; behind it, not.
TEST(Raycast, NearestPlaneOccludes) {
  const cv::Mat a(8, 8, CV_32FC1, cv::Scalar(200)), b(8, 8, CV_32FC1, cv::Scalar(50));
  RaycastLight flat;
  flat.ambient = 1.0;
  RaycastOptions ro;
  ro.supersampling = 2;
  const Pose far = Pose::fromThetaU({0, 0, 2.0}, {0, 0, 0}), near = Pose::fromThetaU({0, 0, 1.0}, {0, 0, 0});
  const std::vector<RaycastPlane> planes = {{a, 1.0, 1.0, true}, {b, 0.2, 0.2, true}};
  const cv::Mat front = raycastView(kCam, planes, [&](double) { return PlanePoses{far, near}; }, flat, ro);
  EXPECT_NEAR(front.at<float>(59, 79), 50.0f, 1e-3);
  const cv::Mat behind = raycastView(kCam, planes, [&](double) { return PlanePoses{near, far}; }, flat, ro);
  EXPECT_NEAR(behind.at<float>(59, 79), 200.0f, 1e-3);
}

// Temporal motion blur: a bright bar moving sideways during the exposure
// smears into a ramp of the width it swept, its total light conserved.
TEST(Raycast, MotionBlurSpreadsTheLightAlongTheMotion) {
  const cv::Mat white(8, 8, CV_32FC1, cv::Scalar(200));
  RaycastLight flat;
  flat.ambient = 1.0;
  RaycastOptions ro;
  ro.background = 0;
  ro.supersampling = 8;
  const double z = 2.0, w = 10.0 * z / kCam.fx;  // a 10 px wide bar
  const double sweep = 20.0 * z / kCam.fx;       // moving 20 px during the exposure
  const auto poses = [&](double s) { return PlanePoses{Pose::fromThetaU({(s - 0.5) * sweep, 0, z}, {0, 0, 0})}; };
  const auto still = [&](double) { return PlanePoses{Pose::fromThetaU({0, 0, z}, {0, 0, 0})}; };
  const std::vector<RaycastPlane> bar = {{white, w, 4 * w, true}};
  ro.time_samples = 16;
  const cv::Mat blurred = raycastView(kCam, bar, poses, flat, ro);
  ro.time_samples = 1;
  const cv::Mat sharp = raycastView(kCam, bar, still, flat, ro);
  const int y = 59;
  double sum_b = 0, sum_s = 0;
  int wide_b = 0;
  for (int x = 0; x < kCam.width; ++x) {
    sum_b += static_cast<double>(blurred.at<float>(y, x));
    sum_s += static_cast<double>(sharp.at<float>(y, x));
    wide_b += blurred.at<float>(y, x) > 5.0f;
  }
  EXPECT_NEAR(sum_b, sum_s, 0.03 * sum_s);  // light is conserved
  EXPECT_NEAR(wide_b, 30, 2);               // 10 px bar + 20 px sweep
  // The centre pixel sees the bar during half of the exposure.
  EXPECT_NEAR(blurred.at<float>(y, 80), 100.0f, 15.0f);
}

TEST(Raycast, BicubicInterpolatesAndKeepsSamples) {
  cv::Mat img(4, 4, CV_32FC1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) img.at<float>(y, x) = static_cast<float>(3 * x + 5 * y);
  EXPECT_NEAR(sampleBicubic(img, 1, 2), 13.0f, 1e-5);
  EXPECT_NEAR(sampleBicubic(img, 1.5, 1.25), 3 * 1.5 + 5 * 1.25, 1e-4);  // Catmull-Rom is exact on linear ramps
}

// Every committed held-out sequence: the ground truth is the projection of
// its poses, and the frame is target-textured where the truth puts it.
TEST(HeldoutSequences, GroundTruthIsTheProjectionOfThePoses) {
  for (const char* name : {"klimt-blur", "solvay-occluder", "face-light", "mire-jumps", "text-tilt"}) {
    const SequenceReader seq(testing::datasetDir(std::string("heldout/") + name).string());
    ASSERT_TRUE(seq.hasPoses()) << name;
    ASSERT_GE(seq.size(), 100u) << name;
    for (std::size_t i = 0; i < seq.size(); i += 17) {
      const Corners c = projectCorners(seq.camera(), seq.target(), seq.poses()[i]);
      for (std::size_t k = 0; k < 4; ++k) EXPECT_LT((c[k] - seq.groundTruth()[i][k]).norm(), 1e-6) << name << " " << i;
    }
    // Frame 0 holds the whole target, away from the border (trackers start there).
    for (const auto& p : seq.groundTruth()[0]) EXPECT_TRUE(seq.camera().contains(p, 2.0)) << name;
  }
}

TEST(HeldoutSequences, GenerationIsDeterministicAndRefusesBadOptions) {
  const testing::TempDir tmp("heldout_gen");
  HeldoutOptions o;
  o.texture_path = "text";
  o.frames = 3;
  o.camera = PinholeCamera(60, 60, 39.5, 29.5, 80, 60);
  o.target_px = 40;
  o.supersampling = 2;
  o.exposure = 0.5;
  o.occluder_passes = 1;
  o.progress = false;
  o.out_dir = tmp / "a";
  o.threads = 1;
  generateHeldoutSequence(o);
  o.out_dir = tmp / "b";
  o.threads = 2;
  generateHeldoutSequence(o);
  const SequenceReader a(tmp / "a"), b(tmp / "b");
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(cv::norm(a.frame(i), b.frame(i), cv::NORM_INF), 0.0);
  o.texture_path = "";
  EXPECT_THROW(generateHeldoutSequence(o), std::invalid_argument);
  o.texture_path = tmp / "missing.png";
  EXPECT_THROW(generateHeldoutSequence(o), std::runtime_error);
  o.texture_path = "text";
  o.crop = {0, 0, 5000, 10};
  EXPECT_THROW(generateHeldoutSequence(o), std::invalid_argument);
}

}  // namespace
}  // namespace invjac
