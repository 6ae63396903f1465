// Frames as cameras and tools write them (io/frame_source): 16-bit
// and float images scaled to 8 bits rather than truncated, a change of depth
// or channels mid-sequence refused with the frame number, frame numbers that
// follow the files' numbering, a start frame, absurd patterns refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "../common/errors.hpp"
#include "../common/temp_dir.hpp"
#include "invjac/io/frame_source.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

// A gradient with some structure, 8-bit.
cv::Mat image8(int shift) {
  cv::Mat m(48, 64, CV_8U);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<uchar>(y, x) = static_cast<uchar>((x * 4 + y * 2 + shift) % 256);
  return m;
}

using testing::errorOf;

double maxDiff(const cv::Mat& a, const cv::Mat& b) {
  double m = 0;
  cv::Mat d;
  cv::absdiff(a, b, d);
  cv::minMaxLoc(d, nullptr, &m);
  return m;
}

TEST(FrameSource, SixteenBitFramesAreScaledNotSaturated) {
  const testing::TempDir d("fs_16bit");
  for (int i = 0; i < 3; ++i) {
    cv::Mat m16;
    image8(i).convertTo(m16, CV_16U, 257);  // 0..255 -> 0..65535
    ASSERT_TRUE(cv::imwrite(d / ("f" + std::to_string(i) + ".png"), m16));
  }
  FrameSource src(d / "f%d.png");
  cv::Mat g;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(src.next(g), FrameSource::Status::Frame);
    ASSERT_EQ(g.type(), CV_8UC1);
    EXPECT_EQ(maxDiff(g, image8(i)), 0.0) << "frame " << i;  // truncation would give 255 almost everywhere
  }
}

TEST(FrameSource, FloatFramesAreScaledByTheirRange) {
  const testing::TempDir d("fs_float");
  cv::Mat unit;
  image8(0).convertTo(unit, CV_32F, 1.0 / 255);  // [0, 1]
  ASSERT_TRUE(cv::imwrite(d / "0000.tiff", unit));
  cv::Mat g;
  FrameSource src(d / "%04d.tiff");
  ASSERT_EQ(src.next(g), FrameSource::Status::Frame);
  EXPECT_LE(maxDiff(g, image8(0)), 1.0);
  // Another range (e.g. a depth or an HDR camera): its min..max.
  cv::Mat wide;
  image8(0).convertTo(wide, CV_32F, 10.0, -1000.0);
  ASSERT_TRUE(cv::imwrite(d / "w0.tiff", wide));
  FrameSource wsrc(d / "w%d.tiff");
  ASSERT_EQ(wsrc.next(g), FrameSource::Status::Frame);
  double lo = 0, hi = 0;
  cv::minMaxLoc(g, &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 255.0);
}

TEST(FrameSource, ADepthOrChannelChangeIsRefusedWithTheFrameNumber) {
  const testing::TempDir d("fs_depth");
  ASSERT_TRUE(cv::imwrite(d / "0001.png", image8(0)));
  ASSERT_TRUE(cv::imwrite(d / "0002.png", image8(1)));
  cv::Mat m16;
  image8(2).convertTo(m16, CV_16U, 257);
  ASSERT_TRUE(cv::imwrite(d / "0003.png", m16));
  cv::Mat colour;
  cv::cvtColor(image8(3), colour, cv::COLOR_GRAY2BGR);
  FrameSource src(d / "%04d.png");
  cv::Mat g;
  ASSERT_EQ(src.next(g), FrameSource::Status::Frame);
  ASSERT_EQ(src.next(g), FrameSource::Status::Frame);
  EXPECT_NE(errorOf([&] { src.next(g); }).find("frame 3 of " + d / "%04d.png" + " is 16-bit with 1 channel, the first frame is 8-bit with 1 channel"),
            std::string::npos);
  ASSERT_TRUE(cv::imwrite(d / "0003.png", colour));
  FrameSource again(d / "%04d.png");
  again.next(g), again.next(g);
  EXPECT_NE(errorOf([&] { again.next(g); }).find("is 8-bit with 3 channels"), std::string::npos);
}

TEST(FrameSource, FrameNumbersFollowTheFilesAndAStartFrame) {
  const testing::TempDir d("fs_numbers");
  for (int i = 1; i <= 4; ++i) ASSERT_TRUE(cv::imwrite(d / ("img_" + std::to_string(1000 + i).substr(1) + ".png"), image8(i)));
  {
    FrameSource src(d / "img_%03d.png");
    EXPECT_EQ(src.firstIndex(), 1);
    cv::Mat g;
    std::vector<int> numbers;
    while (src.next(g) == FrameSource::Status::Frame) numbers.push_back(src.index());
    EXPECT_EQ(numbers, (std::vector<int>{1, 2, 3, 4}));
  }
  {
    FrameSource src(d / "img_%03d.png", 3);
    cv::Mat g;
    ASSERT_EQ(src.next(g), FrameSource::Status::Frame);
    EXPECT_EQ(src.index(), 3);
    EXPECT_EQ(maxDiff(g, image8(3)), 0.0);
  }
  EXPECT_NE(errorOf([&] { FrameSource(d / "img_%03d.png", 9); }).find("for the start frame 9"), std::string::npos);
}

TEST(FrameSource, FrameCountAndFps) {
  const testing::TempDir d("fs_count");
  for (int i = 1; i <= 5; ++i) ASSERT_TRUE(cv::imwrite(d / (std::to_string(i) + ".png"), image8(i)));
  ASSERT_TRUE(cv::imwrite(d / "7.png", image8(7)));  // after a gap: not part of the sequence
  EXPECT_EQ(FrameSource(d / "%d.png").frameCount(), 5);
  EXPECT_EQ(FrameSource(d / "%d.png", 3).frameCount(), 3);  // 3, 4, 5
  EXPECT_EQ(FrameSource(d / "%d.png").fps(), 0.0);
  // A video: its container's count (less the skipped start frames) and rate.
  const std::string video = d / "v.avi";
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 12.5, cv::Size(64, 48), false);
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 8; ++i) w.write(image8(i));
  }
  FrameSource v(video);
  EXPECT_EQ(v.frameCount(), 8);
  EXPECT_NEAR(v.fps(), 12.5, 1e-6);
  EXPECT_EQ(FrameSource(video, 3).frameCount(), 5);
  int n = 0;
  cv::Mat g;
  while (v.next(g) == FrameSource::Status::Frame) ++n;
  EXPECT_EQ(n, 8);
}

TEST(FrameSource, AbsurdPatternsAndCameraIndicesAreRefused) {
  const testing::TempDir d("fs_absurd");
  EXPECT_NE(errorOf([&] { FrameSource(d / "%0999999999d.png"); }).find("field width is above 32 digits"),
            std::string::npos);
  EXPECT_NE(errorOf([] { FrameSource("-3"); }).find("neither a file nor a camera index"), std::string::npos);
  EXPECT_NE(errorOf([] { FrameSource("123456789012"); }).find("out of range"), std::string::npos);
}

}  // namespace
}  // namespace invjac
