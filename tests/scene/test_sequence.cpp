// Sequence folders: writer/reader round trip and validation errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "invjac/core/atomic_file.hpp"
#include "invjac/scene/sequence.hpp"
#include "../common/temp_dir.hpp"
#include "../common/errors.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

using testing::contains;
using testing::errorOf;
using testing::TempDir;

// A small 3-frame sequence with known content.
struct Small {
  PinholeCamera cam{60, 60, 31.5, 23.5, 64, 48};
  std::vector<cv::Mat> frames;
  std::vector<Corners> corners;
  std::vector<Pose> poses;

  explicit Small(const std::string& dir) {
    cv::Mat tex(16, 16, CV_8U);
    cv::randu(tex, 0, 255);
    const SequenceWriter w(dir, cam, PlanarTarget(tex, 0.5, 0.5));
    for (int k = 0; k < 3; ++k) {
      cv::Mat f(cam.height, cam.width, CV_8U);
      cv::randu(f, 0, 255);
      frames.push_back(f);
      poses.push_back(Pose::fromThetaU({0.1 * k, -0.05, 2 + 0.1 * k}, {0.01 * k, 0.3, -1.0 / 3.0}));
      Corners c;
      for (std::size_t i = 0; i < 4; ++i) c[i] = Eigen::Vector2d(10.0 / 3.0 + k + static_cast<double>(i), 7.1 * static_cast<double>(i));
      corners.push_back(c);
    }
    w.writeFrame(2, frames[2]);  // any order
    w.writeFrame(0, frames[0]);
    w.writeFrame(1, frames[1]);
    w.finish(corners, poses, R"({"seed": 3})");
  }
};

TEST(Sequence, FrameNames) {
  EXPECT_EQ(frameFileName(0), "0000.png");
  EXPECT_EQ(frameFileName(42), "0042.png");
  EXPECT_EQ(frameFileName(12345), "12345.png");
}

TEST(Sequence, WriteReadRoundTrip) {
  TempDir dir("seq_roundtrip");
  const Small s(dir.str());
  for (const char* f : {"camera.json", "target.json", "texture.png", "groundtruth.csv", "poses.csv", "meta.json",
                        "frames/0000.png", "frames/0002.png"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const SequenceReader r(dir.str());
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.camera().width, 64);
  EXPECT_EQ(r.camera().cx, 31.5);
  ASSERT_TRUE(r.hasPoses());
  ASSERT_TRUE(r.hasTarget());
  EXPECT_EQ(r.target().widthMetres(), 0.5);
  EXPECT_EQ(r.metaJson(), "{\"seed\": 3}\n");
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(cv::norm(r.frame(k), s.frames[k], cv::NORM_INF), 0.0);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(r.groundTruth()[k][i], s.corners[k][i]);  // exact round trip
    EXPECT_EQ(r.poses()[k].translation(), s.poses[k].translation());
    EXPECT_LT((r.poses()[k].rotation() - s.poses[k].rotation()).norm(), 1e-15);
  }
  EXPECT_EQ(readText(dir / "groundtruth.csv").substr(0, 30), "frame,x0,y0,x1,y1,x2,y2,x3,y3\n");
  EXPECT_EQ(readText(dir / "poses.csv").substr(0, 24), "frame,tx,ty,tz,ux,uy,uz\n");
  EXPECT_THROW(r.frame(3), std::out_of_range);
}

TEST(Sequence, ReaderErrorsNameTheProblem) {
  TempDir dir("seq_errors");
  EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "nope"); }), "not a directory"));
  {
    const Small s(dir / "a");
    fs::remove(dir / "a/camera.json");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "a"); }), "camera.json"));
  }
  {
    const Small s(dir / "b");
    fs::remove(dir / "b/frames/0001.png");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "b"); }), "frame 1 is missing"));
  }
  {
    const Small s(dir / "c");
    writeTextAtomic(dir / "c/groundtruth.csv", "frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,1,2,3,4,5,6,7,8\n");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "c"); }), "1 rows for 3 frames"));
    writeTextAtomic(dir / "c/groundtruth.csv", "frame,x0,y0\n0,1,2\n");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "c"); }), "header must be"));
    writeTextAtomic(dir / "c/groundtruth.csv",
                    "frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,1,2,3,4,5,6,7,8\n2,1,2,3,4,5,6,7,8\n1,1,2,3,4,5,6,7,8\n");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "c"); }), "frame must be 1"));
    writeTextAtomic(dir / "c/groundtruth.csv",
                    "frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,1,2,3,4,5,6,7,8\n1,1,2,3,4,5,6,7,x\n2,1,2,3,4,5,6,7,8\n");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "c"); }), "not a finite number"));
  }
  {
    const Small s(dir / "d");
    writeTextAtomic(dir / "d/poses.csv", "frame,tx,ty,tz,ux,uy,uz\n0,0,0,1,0,0,0\n");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "d"); }), "poses.csv: 1 rows for 3 frames"));
  }
  {
    const Small s(dir / "e");
    writeTextAtomic(dir / "e/camera.json", R"({"fx": 60, "fy": 60, "cx": 31.5, "cy": 23.5, "width": 64})");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "e"); }), "missing field 'height'"));
    writeTextAtomic(dir / "e/camera.json", R"({"fx": 60, "fy": 60, "cx": 31.5, "cy": 23.5, "width": 32, "height": 48})");
    const SequenceReader r(dir / "e");  // valid, but the frames are 64 wide
    EXPECT_TRUE(contains(errorOf([&] { r.frame(0); }), "camera.json says 32x48"));
  }
  {
    const Small s(dir / "f");
    writeTextAtomic(dir / "f/meta.json", "{\"seed\": ");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "f"); }), "meta.json"));
    fs::remove(dir / "f/texture.png");
    fs::remove(dir / "f/meta.json");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "f"); }), "texture.png"));
  }
  {
    const Small s(dir / "g");
    fs::remove_all(dir / "g/frames");
    EXPECT_TRUE(contains(errorOf([&] { SequenceReader r(dir / "g"); }), "missing folder frames/"));
  }
}

TEST(Sequence, WriterChecksItsInput) {
  TempDir dir("seq_writer");
  const PinholeCamera cam(60, 60, 31.5, 23.5, 64, 48);
  const SequenceWriter w(dir.str(), cam, PlanarTarget(cv::Mat(8, 8, CV_8U, cv::Scalar(9)), 1, 1));
  EXPECT_THROW(w.writeFrame(0, cv::Mat(48, 63, CV_8U)), std::invalid_argument);
  EXPECT_THROW(w.writeFrame(0, cv::Mat(48, 64, CV_8UC3)), std::invalid_argument);
  w.writeFrame(0, cv::Mat(48, 64, CV_8U, cv::Scalar(1)));
  const std::vector<Corners> two(2);
  EXPECT_TRUE(contains(errorOf([&] { w.finish(two, {}, ""); }), "frame 1 was not written"));
  EXPECT_THROW(w.finish(std::vector<Corners>(1), std::vector<Pose>(2), ""), std::invalid_argument);
  EXPECT_THROW(w.finish(std::vector<Corners>(1), {}, "not json"), std::runtime_error);
  // No temporary files are left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir.str()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace invjac
