// The tracker's final alignment: inverse-compositional Gauss-Newton with
// gain and bias on the homography (track/alignment.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "invjac/core/random.hpp"
#include "invjac/track/alignment.hpp"
#include "invjac/track/features.hpp"
#include "invjac/track/learning.hpp"
#include "synthetic.hpp"
#include "track/sampling.hpp"

namespace invjac {
namespace {

using testing::discFrame;
using testing::offsetQuad;

struct AlignmentFixture {
  cv::Mat frame0;
  Corners reference;
  InverseCompositionalAligner aligner;
};

AlignmentFixture makeFixture() {
  const cv::Mat f0 = texturedFrame(exampleQuad());
  const Eigen::Vector2i size = templateSizeFor(exampleQuad(), 400);
  const Corners ref = rectangleQuad(size.x(), size.y());
  InverseCompositionalAligner a(f0, homographyFromQuads(ref, exampleQuad()), size.x(), size.y());
  return {f0, ref, std::move(a)};
}

Eigen::Matrix<double, 8, 1> offsets(Rng& rng, double px) {
  Eigen::Matrix<double, 8, 1> d;
  for (int i = 0; i < 8; ++i) d(i) = rng.uniform(-px, px);
  return d;
}

// From 3 px off, under a gain and bias change, to a few hundredths of a
// pixel, in a handful of iterations.
TEST(Alignment, ConvergesFromAFewPixelsUnderAGainAndBiasChange) {
  const AlignmentFixture s = makeFixture();
  EXPECT_EQ(s.aligner.points().size(), 1600u);
  Rng rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    const Corners truth = offsetQuad(exampleQuad(), offsets(rng, 10.0));
    cv::Mat frame = texturedFrame(truth);
    frame.convertTo(frame, CV_8U, 0.7, 30.0);
    const Corners start = offsetQuad(truth, offsets(rng, 3.0));
    ASSERT_GT(cornerError(start, truth), 1.0);
    const auto r = s.aligner.align(frame, homographyFromQuads(s.reference, start), false);
    const double e = cornerError(applyHomography(r.H, s.reference), truth);
    EXPECT_LT(e, 0.05) << "trial " << trial;
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.iterations, 10);
    // The frame is 0.7 I + 30: the map back onto the template.
    EXPECT_NEAR(r.gain, 1 / 0.7, 0.05);
  }
}

// A high-contrast striped bar over a quarter of the template: least
// squares is dragged by it, the robust weights leave it out.
TEST(Alignment, RobustWeightsIgnoreAnOccluder) {
  const AlignmentFixture s = makeFixture();
  Rng rng(7);
  const Corners truth = offsetQuad(exampleQuad(), offsets(rng, 5.0));
  cv::Mat frame = texturedFrame(truth);
  for (int y = 250; y < 350; ++y)
    for (int x = 200; x < 330; ++x) frame.at<unsigned char>(y, x) = ((x / 4) % 2) ? 250 : 20;
  const Corners start = offsetQuad(truth, offsets(rng, 1.0));
  const Eigen::Matrix3d H = homographyFromQuads(s.reference, start);
  const double robust = cornerError(applyHomography(s.aligner.align(frame, H, true).H, s.reference), truth);
  const double plain = cornerError(applyHomography(s.aligner.align(frame, H, false).H, s.reference), truth);
  std::printf("occluded alignment: robust %.3f px, least squares %.3f px\n", robust, plain);
  EXPECT_LT(robust, 0.1);
  EXPECT_LT(robust, 0.5 * plain);
}

// The verification that judges every alignment: robustCorrelation takes
// its median through a histogram (speed); it must be the exact upper
// median of the definition, so the inlier share and the salient agreement
// come out as computed by hand, on skewed residuals with ties.
TEST(Alignment, RobustCorrelationKeepsItsDefinition) {
  Rng rng(11);
  for (int n : {20, 361, 400, 1600}) {
    Eigen::VectorXf a(n), b(n);
    for (int k = 0; k < n; ++k) {
      b(k) = static_cast<float>(rng.uniform(0, 255));
      // Mostly noise, some outliers far off, a few exact ties.
      const double e = k % 7 == 0 ? rng.uniform(-120, 120) : (k % 11 == 0 ? 0.0 : rng.normal(0, 4));
      a(k) = static_cast<float>(0.8 * static_cast<double>(b(k)) + 20 + e);
    }
    Eigen::VectorXf na = a, nb = b;
    ASSERT_TRUE(normalizeFeatures(na) && normalizeFeatures(nb));
    const Eigen::ArrayXf r = (na - nb).array().abs();
    std::vector<float> sorted(r.data(), r.data() + n);
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const float limit = std::max(0.3f, 3.0f * 1.4826f * sorted[static_cast<std::size_t>(n / 2)]);
    int kept = 0, salient = 0, agree = 0;
    for (int k = 0; k < n; ++k) {
      kept += r(k) <= limit;
      if (std::abs(nb(k)) >= 1.0f) {
        ++salient;
        agree += r(k) <= std::max(limit, 0.5f * std::abs(nb(k)));  // or within half its contrast
      }
    }
    double inliers = 0, salient_share = 0;
    robustCorrelation(a, b, &inliers, &salient_share);
    EXPECT_DOUBLE_EQ(inliers, static_cast<double>(kept) / n) << n;
    EXPECT_DOUBLE_EQ(salient_share, static_cast<double>(agree) / salient) << n;
    EXPECT_DOUBLE_EQ(salientAgreement(a, b), salient_share) << n;
  }
}

TEST(Alignment, MostPointsOutsideTheFrameGivesBackTheStart) {
  const AlignmentFixture s = makeFixture();
  Corners far = exampleQuad();
  for (auto& c : far) c.x() += 560;  // 80 % of the template right of a 640-wide frame
  const Eigen::Matrix3d H = homographyFromQuads(s.reference, far);
  const auto r = s.aligner.align(s.frame0, H, false);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(r.H.isApprox(H));
}

// However little of the template's neighbourhood is left in the frame (a
// sliver at a corner), the coarse octaves never sample an image too small
// to take differences on: the alignment gives an answer, never an error.
TEST(Alignment, ASliverOfTheTemplateInAFrameCornerIsNoError) {
  const AlignmentFixture s = makeFixture();
  for (int shift = 400; shift <= 640; shift += 8) {
    Corners far = exampleQuad();
    for (auto& c : far) c += Eigen::Vector2d(shift, 0.75 * shift);
    const Eigen::Matrix3d H = homographyFromQuads(s.reference, far);
    for (const bool robust : {false, true}) {
      InverseCompositionalAligner::Result r;
      EXPECT_NO_THROW(r = s.aligner.align(s.frame0, H, robust)) << shift;
      EXPECT_TRUE(r.H.allFinite()) << shift;
    }
  }
}

TEST(Alignment, RefusesATexturelessOrTinyTemplate) {
  const cv::Mat flat(480, 640, CV_8UC1, cv::Scalar(90));
  const Eigen::Matrix3d H = homographyFromQuads(rectangleQuad(200, 200), exampleQuad());
  EXPECT_THROW(InverseCompositionalAligner(flat, H, 200, 200), std::invalid_argument);
  EXPECT_THROW(InverseCompositionalAligner(texturedFrame(exampleQuad()), H, 4, 200), std::invalid_argument);
}

// Stripes across x only: texture that does not see a slide along y.
cv::Mat stripeFrame() {
  cv::Mat f(480, 640, CV_8UC1);
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) f.at<uchar>(y, x) = cv::saturate_cast<uchar>(128 + 80 * std::sin(x / 6.0));
  return f;
}

// The weakest constraint: rich texture fixes every corner motion; a lone
// disc does not see itself turned about its centre, stripes do not see a
// slide along themselves.
TEST(Alignment, TheWeakestConstraintSeesWhatTheTextureCannotFix) {
  const Eigen::Vector2i size = templateSizeFor(exampleQuad(), 400);
  const Eigen::Matrix3d H = homographyFromQuads(rectangleQuad(size.x(), size.y()), exampleQuad());
  const double textured = makeFixture().aligner.weakestConstraint();
  const double disc = InverseCompositionalAligner(discFrame(), H, size.x(), size.y()).weakestConstraint();
  const double stripes = InverseCompositionalAligner(stripeFrame(), H, size.x(), size.y()).weakestConstraint();
  EXPECT_GT(textured, 0.05);
  EXPECT_LT(disc, 0.01);
  EXPECT_LT(stripes, 0.01);
  // The same texture at twice the contrast or with an offset: the same
  // value (it is measured in the template's own standard deviations).
  cv::Mat brighter;
  makeFixture().frame0.convertTo(brighter, CV_8U, 0.5, 60.0);
  EXPECT_NEAR(InverseCompositionalAligner(brighter, H, size.x(), size.y()).weakestConstraint(), textured,
              0.05 * textured);
}

}  // namespace
}  // namespace invjac
