// The frame's pyramid around a template: box averages that match OpenCV's
// own halving, and maps that put each coarse pixel where it averages.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <opencv2/imgproc.hpp>

#include "../common/kernel_paths.hpp"
#include "track/template_pyramid.hpp"

namespace invjac {
namespace {

cv::Mat noiseFrame(int cols, int rows) {
  cv::Mat frame(rows, cols, CV_8U);
  cv::RNG rng(7);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  return frame;
}

// A template whose neighbourhood is an odd number of pixels wide, so the
// halving has whole 32- and 16-pixel runs and a remainder; with the AVX2
// kernel and without.
void expectHalvesLikeOpenCv() {
  const cv::Mat frame = noiseFrame(640, 480);
  Eigen::Matrix3d H;
  H << 1.0, 0.05, 201.3, -0.03, 1.0, 97.8, 0, 0, 1;
  const FramePyramid p = framePyramid(frame, H, 185, 121, 2);
  ASSERT_EQ(p.images.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const cv::Mat& level = p.images[i];
    // Coarse pixel j averages frame pixels from x0 + 2^(i+1) j on: x0 is
    // where pixel 0's centre maps back to, less half a block.
    const double s = 1 << (i + 1);
    const Eigen::Matrix3d from = p.to_octave[i].inverse();
    const int x0 = static_cast<int>(std::lround(from(0, 2) - 0.5 * (s - 1)));
    const int y0 = static_cast<int>(std::lround(from(1, 2) - 0.5 * (s - 1)));
    EXPECT_NEAR(from(0, 0), s, 1e-12);
    ASSERT_GE(x0, 0);
    ASSERT_GE(y0, 0);
    // Each level halves the one before (the frame's crop for the first).
    const cv::Mat finer =
        i == 0 ? frame(cv::Rect(x0, y0, 2 * level.cols, 2 * level.rows)) : p.images[i - 1];
    cv::Mat expected;
    cv::resize(finer, expected, level.size(), 0, 0, cv::INTER_AREA);
    EXPECT_EQ(cv::norm(level, expected, cv::NORM_INF), 0.0) << "level " << i + 1;
  }
  EXPECT_GT(p.images[0].cols % 16, 0) << "the test should cover a partial run";
  EXPECT_GE(p.images[0].cols % 32, 16) << "the test should cover a 16-pixel run after the 32-pixel ones";
}

TEST(FramePyramid, HalvesLikeOpenCvAreaResampling) { onEveryKernelPath(expectHalvesLikeOpenCv); }

TEST(FramePyramid, NoneForATemplateTooSmallOrRunAway) {
  const cv::Mat frame = noiseFrame(64, 48);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  EXPECT_TRUE(framePyramid(frame, H, 20, 20, 0).images.empty());
  H(0, 0) = H(1, 1) = 1e3;  // a runaway estimate covering far more than the frame
  EXPECT_TRUE(framePyramid(frame, H, 20, 20, 2).images.empty());
}

}  // namespace
}  // namespace invjac
