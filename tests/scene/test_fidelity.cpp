// The renderer against independent references: exact texture reproduction in
// fronto-parallel views, supersampled ray casting and cv::warpPerspective.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "invjac/core/angles.hpp"
#include "invjac/scene/view.hpp"
#include "invjac/track/synthetic_frame.hpp"

namespace invjac {
namespace {

bool sanitized() { return std::getenv("INVJAC_SANITIZED") != nullptr; }

// Bilinear texture lookup, edges repeated (written here independently).
double texel(const cv::Mat& tex, double u, double v) {
  u = std::min(std::max(u, 0.0), tex.cols - 1.0);
  v = std::min(std::max(v, 0.0), tex.rows - 1.0);
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  const int u1 = std::min(u0 + 1, tex.cols - 1), v1 = std::min(v0 + 1, tex.rows - 1);
  const double a = u - u0, b = v - v0;
  auto at = [&](int x, int y) { return static_cast<double>(tex.at<unsigned char>(y, x)); };
  return (1 - b) * ((1 - a) * at(u0, v0) + a * at(u1, v0)) + b * ((1 - a) * at(u0, v1) + a * at(u1, v1));
}

// Reference view by ray casting: every pixel averages S x S rays through its
// area, each intersected with the target plane in the target frame. Pixels
// where some ray misses the target are marked outside (mask 0).
void rayCast(const PinholeCamera& cam, const PlanarTarget& target, const Pose& cMo, int S, cv::Mat& out,
             cv::Mat& mask) {
  out.create(cam.height, cam.width, CV_64F);
  mask = cv::Mat::zeros(cam.height, cam.width, CV_8U);
  const Pose oMc = cMo.inverse();
  const Eigen::Vector3d origin = oMc.translation();
  const cv::Mat& tex = target.texture();
  const double W = target.widthMetres(), H = target.heightMetres();
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      double sum = 0;
      bool all = true;
      for (int j = 0; j < S && all; ++j)
        for (int i = 0; i < S && all; ++i) {
          const double px = x - 0.5 + (i + 0.5) / S, py = y - 0.5 + (j + 0.5) / S;
          const Eigen::Vector3d dir = oMc.rotation() * Eigen::Vector3d((px - cam.cx) / cam.fx, (py - cam.cy) / cam.fy, 1);
          const double lambda = -origin.z() / dir.z();
          if (!(lambda > 0)) {
            all = false;
            break;
          }
          const Eigen::Vector3d P = origin + lambda * dir;
          const double u = (P.x() / W + 0.5) * tex.cols - 0.5, v = (P.y() / H + 0.5) * tex.rows - 0.5;
          if (u < -0.5 || v < -0.5 || u > tex.cols - 0.5 || v > tex.rows - 0.5) {
            all = false;
            break;
          }
          sum += texel(tex, u, v);
        }
      if (all) {
        out.at<double>(y, x) = sum / (S * S);
        mask.at<unsigned char>(y, x) = 255;
      }
    }
  // Keep pixels well inside: edge pixels mix target and background.
  cv::erode(mask, mask, cv::Mat::ones(5, 5, CV_8U));
}

double meanAbsDiff(const cv::Mat& a8, const cv::Mat& ref64, const cv::Mat& mask) {
  double sum = 0;
  int n = 0;
  for (int y = 0; y < a8.rows; ++y)
    for (int x = 0; x < a8.cols; ++x)
      if (mask.at<unsigned char>(y, x)) {
        sum += std::abs(a8.at<unsigned char>(y, x) - ref64.at<double>(y, x));
        ++n;
      }
  EXPECT_GT(n, 500) << "too few target pixels to compare";
  return sum / std::max(n, 1);
}

TEST(Fidelity, FrontoParallelOneToOneReproducesTheTexture) {
  // 512 texels over 512 pixels, texel edges on pixel edges.
  const PinholeCamera cam(500, 500, 299.5, 299.5, 600, 600);
  const PlanarTarget target = PlanarTarget::builtin(1.0, 1.0);
  const ViewRenderer renderer(cam, target);
  const cv::Mat view = renderer.render(Pose::fromThetaU({0, 0, 500.0 / 512.0}, {0, 0, 0}));
  const cv::Mat inner = view(cv::Rect(44, 44, 512, 512));
  EXPECT_EQ(cv::norm(inner, target.texture(), cv::NORM_INF), 0.0);
  EXPECT_EQ(view.at<unsigned char>(43, 300), 128);  // background just outside
}

TEST(Fidelity, FrontoParallelHalfScaleIsTheAreaAveragedTexture) {
  const PinholeCamera cam;  // 640x480, principal point at the centre
  const PlanarTarget target = PlanarTarget::builtin(1.0, 1.0);
  const ViewRenderer renderer(cam, target);
  const cv::Mat view = renderer.renderFloat(Pose::fromThetaU({0, 0, 500.0 / 256.0}, {0, 0, 0}));
  cv::Mat expected;
  cv::resize(target.texture(), expected, cv::Size(256, 256), 0, 0, cv::INTER_AREA);
  expected.convertTo(expected, CV_32F);
  // Edges at 191.5 .. 447.5 and 111.5 .. 367.5.
  const cv::Mat inner = view(cv::Rect(192, 112, 256, 256));
  EXPECT_LT(cv::norm(inner, expected, cv::NORM_INF), 0.75);  // INTER_AREA rounds to 8 bits
  EXPECT_LT(cv::norm(inner, expected, cv::NORM_L1) / (256.0 * 256.0), 0.3);
}

struct Case {
  const char* name;
  Pose pose;
};

std::vector<Case> cases() {
  return {
      {"frontal", Pose::fromThetaU({0.05, -0.03, 2.0}, {0, 0, 0})},
      {"in-plane 50deg", Pose::fromThetaU({-0.1, 0.05, 2.2}, {0, 0, 50 * kDegree})},
      {"oblique 45deg", Pose::fromThetaU({0, 0, 2.0}, {45 * kDegree, 10 * kDegree, 0})},
      {"oblique 65deg", Pose::fromThetaU({0.0, 0.1, 1.8}, {5 * kDegree, 65 * kDegree, 20 * kDegree})},
      {"minified 4x", Pose::fromThetaU({0.2, 0.1, 7.8}, {10 * kDegree, -15 * kDegree, 30 * kDegree})},
      {"magnified", Pose::fromThetaU({0.1, 0.1, 0.7}, {-5 * kDegree, 5 * kDegree, 0})},
      {"rot-oblique", Pose(rotationExp({0, 0, 45 * kDegree}) * rotationExp({0, 70 * kDegree, 0}), {0, 0, 2.5})},
      {"rot-oblique-far", Pose(rotationExp({0, 0, 40 * kDegree}) * rotationExp({65 * kDegree, 0, 0}), {0, 0, 5})},
  };
}

TEST(Fidelity, AgreesWithSupersampledRayCasting) {
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  const ViewRenderer renderer(cam, target);
  const int S = sanitized() ? 3 : 6;
  for (const Case& c : cases()) {
    cv::Mat ref, mask;
    rayCast(cam, target, c.pose, S, ref, mask);
    const double mad = meanAbsDiff(renderer.render(c.pose), ref, mask);
    EXPECT_LT(mad, 3.0) << c.name;
  }
}

TEST(Fidelity, AgreesWithWarpPerspectiveWhenNotMinified) {
  // warpPerspective samples the texture bilinearly through the same
  // homography, without filtering: a reference where no filtering is needed.
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  const ViewRenderer renderer(cam, target);
  const Pose pose = Pose::fromThetaU({0.02, 0.0, 0.9}, {10 * kDegree, -8 * kDegree, 25 * kDegree});
  const Eigen::Matrix3d H = homographyFromPose(cam, target, pose);
  cv::Mat warped(cam.height, cam.width, target.texture().type(), cv::Scalar(0));
  cv::Mat mask(cam.height, cam.width, CV_8U, cv::Scalar(0));
  pasteImage(target.texture(), H, warped);
  pasteImage(cv::Mat(target.texture().size(), CV_8U, cv::Scalar(255)), H, mask);
  // Compared well inside the texture only (its border pixels blend with the background).
  cv::threshold(mask, mask, 254, 255, cv::THRESH_BINARY);
  cv::erode(mask, mask, cv::Mat::ones(5, 5, CV_8U));
  cv::Mat ref;
  warped.convertTo(ref, CV_64F);
  EXPECT_LT(meanAbsDiff(renderer.render(pose), ref, mask), 1.0);
}

TEST(Fidelity, MinifiedViewsAreFilteredNotAliased) {
  // Far away, a bilinear (unfiltered) lookup picks texels at random and
  // departs from the area average; the mip-mapped view stays close to it.
  const PinholeCamera cam;
  const PlanarTarget target = PlanarTarget::builtin();
  const Pose far = Pose::fromThetaU({0.1, -0.1, 12.0}, {0, 0, 20 * kDegree});
  RenderOptions plain;
  plain.antialias = false;
  cv::Mat ref, mask;
  rayCast(cam, target, far, sanitized() ? 6 : 10, ref, mask);
  const double filtered = meanAbsDiff(ViewRenderer(cam, target).render(far), ref, mask);
  const double aliased = meanAbsDiff(ViewRenderer(cam, target, plain).render(far), ref, mask);
  EXPECT_LT(filtered, 0.6 * aliased) << "filtered " << filtered << " aliased " << aliased;
}

}  // namespace
}  // namespace invjac
