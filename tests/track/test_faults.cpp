// Mid-run faults: unreadable frames, a sequence or video that ends early, a
// target that leaves the view or is fully occluded for a stretch, an
// interrupt. The tracker reports `lost`, keeps finite corners, recovers once
// the target is visible again, and the track CSV stays parseable with one
// row per processed frame throughout.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "invjac/core/atomic_file.hpp"
#include "invjac/core/interrupt.hpp"
#include "invjac/io/frame_source.hpp"
#include "invjac/track/track_file.hpp"
#include "invjac/scene/dataset.hpp"
#include "invjac/track/run.hpp"
#include "invjac/track/tracker.hpp"
#include "synthetic.hpp"
#include "track/checkpoint.hpp"
#include "../common/datasets.hpp"
#include "../common/temp_dir.hpp"

namespace fs = std::filesystem;

namespace invjac {
namespace {

class Faults : public ::testing::Test {
 protected:
  void SetUp() override { fs::create_directories(dir_.path() / "frames"); }

  // dir/frames/0000.png... : frames [0, n) of datasets/slow, except `skip`.
  std::string copySlowFrames(int n, const std::vector<int>& skip = {}) {
    for (int i = 0; i < n; ++i) {
      if (std::find(skip.begin(), skip.end(), i) != skip.end()) continue;
      char name[16];
      std::snprintf(name, sizeof name, "%04d.png", i);
      fs::copy_file(testing::datasetDir("slow") / "frames" / name, dir_.path() / "frames" / name);
    }
    return dir_ / "frames/%04d.png";
  }

  std::string path(const std::string& rel) const { return dir_ / rel; }

  const testing::TempDir dir_{"faults_" +
                             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name())};
};

std::vector<TrackRow> slowTruth() { return readCornerTrack((testing::datasetDir("slow") / "groundtruth.csv").string()); }

TrackerLearnOptions quick() {
  TrackerLearnOptions c;
  c.threads = 2;
  return c;
}

TrackRunOptions quiet(const std::string& output = "") {
  TrackRunOptions o;
  o.progress = false;
  o.output = output;
  return o;
}

bool finite(const Corners& q) {
  for (const auto& c : q)
    if (!c.allFinite()) return false;
  return true;
}

// One row per processed frame, numbered 0..n-1, finite corners, and the same
// rows in the CSV on disk.
void expectValidTrack(const std::vector<TrackRow>& rows, const std::string& csv) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].frame, static_cast<int>(i));
    EXPECT_TRUE(finite(rows[i].corners)) << "frame " << i;
  }
  const std::vector<TrackRow> back = readCornerTrack(csv);
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].frame, rows[i].frame);
    EXPECT_EQ(back[i].ok, rows[i].ok);
    EXPECT_LT(cornerError(back[i].corners, rows[i].corners), 1e-6);
  }
}

// A long run rewrites its checkpoints a bounded number of times per row:
// every 100 rows at first, then every 10 % of the track.
TEST(Checkpoints, RewritesStayLinearInTheTrackLength) {
  EXPECT_EQ(nextCheckpoint(0, 100), 100u);
  EXPECT_EQ(nextCheckpoint(100, 100), 200u);
  EXPECT_EQ(nextCheckpoint(5000, 100), 5500u);
  EXPECT_EQ(nextCheckpoint(5000, 0), 0u);
  const std::size_t frames = 1000000;
  std::size_t written = 0, rewrites = 0;
  for (std::size_t at = nextCheckpoint(0, 100); at <= frames; at = nextCheckpoint(at, 100)) {
    written += at;
    ++rewrites;
  }
  EXPECT_LT(written, 11 * frames);  // every 100 rows: 5000 x the track length
  EXPECT_LT(rewrites, 200u);
}

TEST_F(Faults, UnreadableFramesInTheMiddleAreLostAndTrackingGoesOn) {
  const int n = 30;
  const std::string pattern = copySlowFrames(n, {10, 11});
  // Frame 10: not an image at all; frame 11: the first half of a PNG.
  std::ofstream(path("frames/0010.png"), std::ios::binary) << "this is not a PNG file\n";
  {
    const std::string bytes = readText((testing::datasetDir("slow") / "frames" / "0011.png").string());
    std::ofstream(path("frames/0011.png"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const auto gt = slowTruth();
  FrameSource src(pattern);
  HyperplaneTracker tracker(quick());
  TrackRunOptions ro = quiet(path("track.csv"));
  ro.checkpoint_every = 7;
  // The file on disk is a complete track at every moment: a checkpoint with
  // a multiple of 7 rows (or nothing yet).
  int checked = 0;
  ro.on_frame = [&](const cv::Mat&, const TrackRow& row, const TrackRow*) {
    if (!fs::exists(path("track.csv"))) {
      EXPECT_LT(row.frame, 7);
      return;
    }
    const auto on_disk = readCornerTrack(path("track.csv"));
    EXPECT_EQ(on_disk.size() % 7, 0u);
    EXPECT_LE(on_disk.size(), static_cast<std::size_t>(row.frame) + 1);
    ++checked;
  };
  std::vector<TrackRow> rows;
  const TrackSummary s = runTracking(src, tracker, gt.front().corners, &gt, ro, &rows);
  EXPECT_GT(checked, 10);
  ASSERT_EQ(s.frames, n);
  EXPECT_EQ(s.unreadable_frames, 2);
  EXPECT_EQ(s.lost_frames, 2);
  EXPECT_EQ(s.first_lost_frame, 10);
  EXPECT_FALSE(rows[10].ok);
  EXPECT_FALSE(rows[11].ok);
  // No image: the last estimate is kept, not invented.
  EXPECT_EQ(cornerError(rows[10].corners, rows[9].corners), 0.0);
  EXPECT_EQ(cornerError(rows[11].corners, rows[9].corners), 0.0);
  // The slow motion (1-3 px per frame) over the two missing frames stays
  // within the cascade's range: tracking resumes at once, accurately.
  for (int i = 12; i < n; ++i) {
    EXPECT_TRUE(rows[i].ok) << "frame " << i;
    EXPECT_LT(cornerError(rows[i].corners, gt[i].corners), 1.0) << "frame " << i;
  }
  expectValidTrack(rows, path("track.csv"));
}

TEST_F(Faults, SequenceEndingEarlyOrWithAGapGivesAValidShorterTrack) {
  // Frames 0..14 exist, 15 is missing, 16..19 exist: an image sequence ends
  // at its first gap (a camera that stops delivering looks the same).
  const std::string pattern = copySlowFrames(20, {15});
  const auto gt = slowTruth();  // 100 rows: more than the frames
  FrameSource src(pattern);
  HyperplaneTracker tracker(quick());
  std::vector<TrackRow> rows;
  const TrackSummary s = runTracking(src, tracker, gt.front().corners, &gt, quiet(path("track.csv")), &rows);
  EXPECT_EQ(s.frames, 15);
  EXPECT_EQ(s.gt_frames, 15);
  EXPECT_EQ(s.lost_frames, 0);
  EXPECT_FALSE(s.interrupted);
  expectValidTrack(rows, path("track.csv"));
}

TEST_F(Faults, TruncatedVideoEndsEarlyWithAValidTrack) {
  // 40 frames of datasets/slow as an MJPG AVI, then cut at 60%: the decoder
  // stops somewhere in the middle; whatever it delivered is tracked.
  const int n = 40;
  const std::string video = path("slow.avi");
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, cv::Size(640, 480), false);
    if (!w.isOpened()) GTEST_SKIP() << "no MJPG video writer in this OpenCV build";
    for (int i = 0; i < n; ++i) {
      char name[16];
      std::snprintf(name, sizeof name, "%04d.png", i);
      w.write(cv::imread((testing::datasetDir("slow") / "frames" / name).string(), cv::IMREAD_GRAYSCALE));
    }
  }
  fs::resize_file(video, fs::file_size(video) * 6 / 10);
  const auto gt = slowTruth();
  FrameSource src(video);
  HyperplaneTracker tracker(quick());
  std::vector<TrackRow> rows;
  const TrackSummary s = runTracking(src, tracker, gt.front().corners, &gt, quiet(path("track.csv")), &rows);
  EXPECT_GT(s.frames, 5);
  EXPECT_LT(s.frames, n);
  // JPEG artefacts cost some accuracy, not the track.
  EXPECT_EQ(s.lost_frames, 0);
  EXPECT_LT(s.corner_error_max_px, 2.0);
  expectValidTrack(rows, path("track.csv"));
}

TEST_F(Faults, FullOcclusionForAStretchIsLostThenRecovered) {
  // The texture drifts 1.5 px per frame to the right; frames 12..21 are
  // covered entirely by a flat patch.
  const int n = 34, occluded_from = 12, occluded_to = 21;
  const Corners q0 = exampleQuad();
  auto truth = [&](int k) {
    Corners q = q0;
    for (auto& c : q) c.x() += 1.5 * k;
    return q;
  };
  for (int k = 0; k < n; ++k) {
    cv::Mat f = texturedFrame(truth(k));
    if (k >= occluded_from && k <= occluded_to) cv::rectangle(f, cv::Rect(150, 80, 360, 320), cv::Scalar(128), cv::FILLED);
    char name[16];
    std::snprintf(name, sizeof name, "%04d.png", k);
    ASSERT_TRUE(cv::imwrite(path("frames/" + std::string(name)), f));
  }
  FrameSource src(path("frames/%04d.png"));
  HyperplaneTracker tracker(quick());
  std::vector<TrackRow> rows;
  const TrackSummary s = runTracking(src, tracker, q0, nullptr, quiet(path("track.csv")), &rows);
  ASSERT_EQ(s.frames, n);
  for (int k = occluded_from; k <= occluded_to; ++k) {
    EXPECT_FALSE(rows[k].ok) << "frame " << k;
    // Lost frames keep the last good estimate: sane, not drifting.
    EXPECT_LT(cornerError(rows[k].corners, truth(occluded_from - 1)), 1.0) << "frame " << k;
  }
  // Back in view 10 frames (15 px) later: the cascade's coarse level (25%
  // of a 200 px template) covers the jump, so it finds the target on the
  // first frame (not yet ok: the next frame confirms it).
  EXPECT_FALSE(rows[occluded_to + 1].ok);
  for (int k = occluded_to + 1; k < n; ++k) {
    if (k > occluded_to + 1) {
      EXPECT_TRUE(rows[k].ok) << "frame " << k;
    }
    EXPECT_LT(cornerError(rows[k].corners, truth(k)), 1.0) << "frame " << k;
  }
  for (int k = 0; k < occluded_from; ++k) EXPECT_TRUE(rows[k].ok) << "frame " << k;
  expectValidTrack(rows, path("track.csv"));
}

TEST_F(Faults, TargetLeavingTheViewAndComingBackIsRecovered) {
  const testing::LeaveViewSequence seq = testing::writeLeaveViewSequence(path("leave"));
  const DatasetSummary& made = seq.made;
  const std::vector<TrackRow>& gt = seq.ground_truth;
  ASSERT_GT(made.frames_outside, 0);
  FrameSource src(path("leave"));
  HyperplaneTracker tracker(quick());
  std::vector<TrackRow> rows;
  const TrackSummary s = runTracking(src, tracker, gt.front().corners, &gt, quiet(path("track.csv")), &rows);
  ASSERT_EQ(s.frames, made.frames);
  EXPECT_GT(s.lost_frames, 0);
  // The frames after the last one with the target (even partly) outside the
  // image: it is back, so the tracker must have found it again.
  const PinholeCamera cam(500, 500, 319.5, 239.5, 640, 480);
  int last_out = -1;
  for (std::size_t i = 0; i < gt.size(); ++i)
    for (const auto& c : gt[i].corners)
      if (!cam.contains(c)) last_out = static_cast<int>(i);
  ASSERT_GE(last_out, 0);
  ASSERT_LT(last_out + 5, s.frames) << "the sequence must end with the target back in view";
  int recovered = 0;
  for (int i = last_out + 5; i < s.frames; ++i) {
    EXPECT_TRUE(rows[i].ok) << "frame " << i;
    EXPECT_LT(cornerError(rows[i].corners, gt[i].corners), 3.0) << "frame " << i;
    ++recovered;
  }
  EXPECT_GT(recovered, 0);
  expectValidTrack(rows, path("track.csv"));
}

TEST_F(Faults, InterruptStopsWithACompleteTrack) {
  const std::string pattern = copySlowFrames(20);
  const auto gt = slowTruth();
  FrameSource src(pattern);
  HyperplaneTracker tracker(quick());
  TrackRunOptions ro = quiet(path("track.csv"));
  ro.on_frame = [](const cv::Mat&, const TrackRow& row, const TrackRow*) {
    if (row.frame == 7) requestInterrupt(SIGINT);  // as the SIGINT handler would
  };
  std::vector<TrackRow> rows;
  const TrackSummary s = runTracking(src, tracker, gt.front().corners, &gt, ro, &rows);
  clearInterrupt();
  EXPECT_TRUE(s.interrupted);
  EXPECT_EQ(s.frames, 8);
  expectValidTrack(rows, path("track.csv"));
}

}  // namespace
}  // namespace invjac
