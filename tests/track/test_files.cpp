// Track files, frame sources and model files: round trips and clear errors.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/hash.hpp"
#include "invjac/core/atomic_file.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/track/model_io.hpp"
#include "invjac/track/tracker.hpp"
#include "synthetic.hpp"
#include "../common/errors.hpp"
#include "../common/temp_dir.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

using testing::errorOf;

TEST(TrackFile, RoundTripsAndReadsGroundTruth) {
  const testing::TempDir tmp("track_csv");
  const std::string dir = tmp.str();
  std::vector<TrackRow> rows(3);
  for (int i = 0; i < 3; ++i) {
    rows[i].frame = i;
    rows[i].corners = exampleQuad();
    rows[i].corners[2].x() += 0.123456789 * i;
    rows[i].ok = i != 1;
  }
  writeTrackCsv(dir + "/t.csv", rows);
  const auto back = readCornerTrack(dir + "/t.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_FALSE(back[1].ok);
  EXPECT_NEAR(back[2].corners[2].x(), rows[2].corners[2].x(), 1e-8);
  writeTextAtomic(dir + "/gt.csv", "frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,1,2,3,4,5,6,7,8\n");
  const auto gt = readCornerTrack(dir + "/gt.csv");
  ASSERT_EQ(gt.size(), 1u);
  EXPECT_TRUE(gt[0].ok);
  writeTextAtomic(dir + "/bad.csv", "frame,x0\n0,1\n");
  EXPECT_NE(errorOf([&] { readCornerTrack(dir + "/bad.csv"); }).find("header"), std::string::npos);
  writeTextAtomic(dir + "/bad2.csv", "frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,1,2,3,4,5,6,7,zz\n");
  EXPECT_NE(errorOf([&] { readCornerTrack(dir + "/bad2.csv"); }).find("row 1"), std::string::npos);
  EXPECT_FALSE(errorOf([&] { readCornerTrack(dir + "/missing.csv"); }).empty());
  // Non-finite corners are not numbers; a lost frame may have none at all.
  writeTextAtomic(dir + "/inf.csv", "frame,x0,y0,x1,y1,x2,y2,x3,y3\n0,1,2,3,4,5,6,7,inf\n");
  EXPECT_NE(errorOf([&] { readCornerTrack(dir + "/inf.csv"); }).find("not a finite number"), std::string::npos);
  writeTextAtomic(dir + "/lost.csv", "frame,x0,y0,x1,y1,x2,y2,x3,y3,status\n7,,,,,,,,,lost\n");
  const auto lost = readCornerTrack(dir + "/lost.csv");
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].frame, 7);
  EXPECT_FALSE(lost[0].ok);
  EXPECT_TRUE(std::isnan(lost[0].corners[0].x()));
  EXPECT_NE(formatTrackCsv(lost).find("7,,,,,,,,,lost"), std::string::npos);
}

TEST(FrameSourceTest, ReadsPatternsAndSequenceFoldersAndExplainsFailures) {
  const testing::TempDir tmp("track_frames");
  const std::string dir = tmp.str();
  fs::create_directories(dir + "/seq/frames");
  for (int i = 0; i < 3; ++i) {
    const cv::Mat f(20, 30, CV_8UC1, cv::Scalar(10 * i));
    char name[64];
    std::snprintf(name, sizeof name, "%s/seq/frames/%04d.png", dir.c_str(), i);
    ASSERT_TRUE(cv::imwrite(name, f));
  }
  FrameSource seq(dir + "/seq");
  EXPECT_EQ(seq.sequenceFolder(), dir + "/seq");
  cv::Mat f;
  int n = 0;
  while (seq.read(f)) {
    EXPECT_EQ(f.type(), CV_8UC1);
    EXPECT_EQ(f.at<unsigned char>(0, 0), 10 * n);
    ++n;
  }
  EXPECT_EQ(n, 3);
  FrameSource pat(dir + "/seq/frames/%04d.png");
  n = 0;
  while (pat.read(f)) ++n;
  EXPECT_EQ(n, 3);
  EXPECT_NE(errorOf([&] { FrameSource s(dir + "/nothing.mp4"); }).find("does not exist"), std::string::npos);
  EXPECT_NE(errorOf([&] { FrameSource s(dir); }).find("not a sequence folder"), std::string::npos);
  EXPECT_NE(errorOf([&] { FrameSource s(dir + "/seq/frames/%s.png"); }).find("%d"), std::string::npos);
}

class ModelFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    TrackerLearnOptions c;
    c.points = 100;
    c.samples_per_level = 300;
    c.threads = 2;
    c.template_width = 151;  // grid coordinates that single precision rounds
    c.template_height = 127;
    frame_ = new cv::Mat(texturedFrame(exampleQuad()));
    model_ = new TrackerModel(learnTrackerModel(*frame_, exampleQuad(), c));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete frame_;
  }
  static cv::Mat* frame_;
  static TrackerModel* model_;
};
cv::Mat* ModelFiles::frame_ = nullptr;
TrackerModel* ModelFiles::model_ = nullptr;

TEST_F(ModelFiles, SaveLoadRoundTripTracksIdentically) {
  const testing::TempDir tmp("track_model");
  const std::string dir = tmp.str();
  saveTrackerModel(dir + "/m.bin", *model_);
  const TrackerModel back = loadTrackerModel(dir + "/m.bin");
  ASSERT_EQ(back.levels.size(), model_->levels.size());
  ASSERT_EQ(back.points.size(), model_->points.size());
  // The file keeps points in single precision; the learner places them so.
  for (std::size_t k = 0; k < back.points.size(); ++k) EXPECT_EQ(back.points[k], model_->points[k]) << k;
  EXPECT_EQ(back.config.template_width, model_->config.template_width);
  for (std::size_t l = 0; l < back.levels.size(); ++l) {
    EXPECT_EQ((back.levels[l].J - model_->levels[l].J).norm(), 0.0f);
    ASSERT_GT(back.levels[l].precision.size(), 0);
    EXPECT_EQ((back.levels[l].precision - model_->levels[l].precision).norm(), 0.0f);
  }
  EXPECT_EQ((back.reference - model_->reference).norm(), 0.0f);
  EXPECT_TRUE(checkModelFits(back, model_->config).ok());

  Eigen::Matrix<double, 8, 1> d;
  d << 9, -4, 6, 3, -5, 8, 7, -6;
  const cv::Mat moved = texturedFrame(testing::offsetQuad(exampleQuad(), d));
  HyperplaneTracker a(*model_), b(back);
  a.initialize(*frame_, exampleQuad());
  b.initialize(*frame_, exampleQuad());
  const TrackStep sa = a.track(moved), sb = b.track(moved);
  EXPECT_TRUE(sa.ok());
  EXPECT_LT(cornerError(sa.corners, sb.corners), 1e-9);
}

// Format-1 files, which carry no precision matrices, still load; such a
// model tracks, leaving missing samples at zero instead of predicting
// without them.
TEST(ModelFilesV1, OldFormatLoadsWithoutPrecision) {
  const TrackerModel v1 = loadTrackerModel(std::string(INVJAC_SOURCE_DIR) + "/fuzz/corpus/tracker_model/homography.model");
  ASSERT_FALSE(v1.levels.empty());
  for (const CascadeLevel& l : v1.levels) EXPECT_EQ(l.precision.size(), 0);
  // And a model saved without them round-trips as such.
  TrackerModel copy = v1;
  const testing::TempDir tmp("track_model_v1");
  const std::string dir = tmp.str();
  saveTrackerModel(dir + "/m.bin", copy);
  const TrackerModel back = loadTrackerModel(dir + "/m.bin");
  for (const CascadeLevel& l : back.levels) EXPECT_EQ(l.precision.size(), 0);
}

TEST_F(ModelFiles, TruncatedCorruptAndMismatchingModelsFailClearly) {
  const testing::TempDir tmp("track_model_bad");
  const std::string dir = tmp.str();
  const std::string path = dir + "/m.bin";
  saveTrackerModel(path, *model_);
  const std::string bytes = readText(path);
  writeTextAtomic(dir + "/cut.bin", bytes.substr(0, bytes.size() - 100));
  EXPECT_NE(errorOf([&] { loadTrackerModel(dir + "/cut.bin"); }).find("truncated"), std::string::npos);
  writeTextAtomic(dir + "/head.bin", bytes.substr(0, 30));
  EXPECT_NE(errorOf([&] { loadTrackerModel(dir + "/head.bin"); }).find("truncated"), std::string::npos);
  writeTextAtomic(dir + "/junk.bin", "hello world, not a model at all");
  EXPECT_NE(errorOf([&] { loadTrackerModel(dir + "/junk.bin"); }).find("not an invjac tracker model"), std::string::npos);
  std::string v9 = bytes;
  v9[8] = 9;
  writeTextAtomic(dir + "/v9.bin", v9);
  EXPECT_NE(errorOf([&] { loadTrackerModel(dir + "/v9.bin"); }).find("version"), std::string::npos);
  EXPECT_NE(errorOf([&] { loadTrackerModel(dir + "/none.bin"); }).find("cannot open"), std::string::npos);
  TrackerLearnOptions pose;
  pose.warp = WarpType::Pose;
  EXPECT_EQ(checkModelFits(*model_, pose).mismatch, ModelMismatch::Warp);
  EXPECT_NE(checkModelFits(*model_, pose).message.find("homography"), std::string::npos);
}

// A model file that lies is refused, naming the file (docs/design.md,
// "Tracker model files"): damage anywhere (the checksum), and what a file
// with a matching checksum may still claim: sample points off the
// template (NaN, 1e30), absurd counts, a header longer than the file.
TEST_F(ModelFiles, DamagedOrLyingModelsAreRefused) {
  const testing::TempDir tmp("track_model_damage");
  const std::string dir = tmp.str();
  saveTrackerModel(dir + "/m.bin", *model_);
  const std::string good = readText(dir + "/m.bin");
  std::uint64_t header_length = 0;
  std::memcpy(&header_length, good.data() + 12, 8);
  const std::string header = good.substr(20, header_length);
  const std::string payload = good.substr(20 + header_length, good.size() - 20 - header_length - 8);
  // A file with this header and payload and a correct checksum.
  auto rebuilt = [&](const std::string& h, const std::string& p) {
    std::string out = good.substr(0, 12);
    const std::uint64_t n = h.size();
    out.append(reinterpret_cast<const char*>(&n), 8);
    out += h + p;
    const std::uint64_t sum = fnv1a64(out.data(), out.size());
    out.append(reinterpret_cast<const char*>(&sum), 8);
    return out;
  };
  auto withPoint = [&](float x) {
    std::string p = payload;
    std::memcpy(p.data() + 8 * 7, &x, sizeof x);  // the x of sample point 7
    return rebuilt(header, p);
  };
  auto withHeaderValue = [&](const std::string& key, const std::string& value) {
    const std::size_t at = header.find("\"" + key + "\":");
    const std::size_t from = at + key.size() + 3, to = header.find_first_of(",}", from);
    return rebuilt(header.substr(0, from) + value + header.substr(to), payload);
  };
  std::string flipped = good;
  flipped[20 + header_length + 4000] = static_cast<char>(flipped[20 + header_length + 4000] ^ 0x04);
  std::string long_header = good;
  const std::uint64_t huge = std::uint64_t{1} << 62;
  std::memcpy(long_header.data() + 12, &huge, 8);
  const std::vector<std::pair<std::string, std::pair<std::string, std::string>>> cases = {
      {"zeroed", {std::string(good.size(), '\0'), "bad magic"}},
      {"one bit flipped in a J+", {flipped, "checksum mismatch"}},
      {"truncated", {good.substr(0, good.size() - 1), "truncated file"}},
      {"header longer than the file", {long_header, "truncated file (header)"}},
      {"NaN sample point", {withPoint(std::nanf("")), "sample point 7"}},
      {"1e30 sample point", {withPoint(1e30f), "lies off the 151x127 template"}},
      {"samples_per_level 2^62", {withHeaderValue("samples_per_level", "4611686018427387904"), "samples_per_level 4611686018427387904 is out of range"}},
      {"negative points", {withHeaderValue("points", "-100"), "points -100 is out of range"}},
      {"template of 2^40 pixels", {withHeaderValue("template_width", "1099511627776"), "template_width"}},
  };
  for (const auto& [what, c] : cases) {
    SCOPED_TRACE(what);
    writeTextAtomic(dir + "/bad.bin", c.first);
    const std::string e = errorOf([&] { loadTrackerModel(dir + "/bad.bin"); });
    EXPECT_NE(e.find("load model " + dir + "/bad.bin: "), std::string::npos) << e;
    EXPECT_NE(e.find(c.second), std::string::npos) << e;
  }
  // The untouched rebuild loads: the cases above fail for what they changed.
  writeTextAtomic(dir + "/same.bin", rebuilt(header, payload));
  EXPECT_EQ(loadTrackerModel(dir + "/same.bin").points.size(), model_->points.size());
  // A folder or a FIFO as --model: a clear message, never a hang.
  EXPECT_NE(errorOf([&] { loadTrackerModel(dir); }).find("is a directory"), std::string::npos);
  ASSERT_EQ(::mkfifo((dir + "/fifo.bin").c_str(), 0600), 0);
  EXPECT_NE(errorOf([&] { loadTrackerModel(dir + "/fifo.bin"); }).find("is a FIFO"), std::string::npos);
}

}  // namespace
}  // namespace invjac
